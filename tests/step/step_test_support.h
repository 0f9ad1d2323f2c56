#pragma once
// Helpers shared by the step text tests: small Part 21 files built in code, and the corpus.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "step/part21.h"

namespace knotmark::step::test {

/// The scan of a text the test itself wrote; a scan error fails and ends the test binary.
inline Part21File scanned(const std::string& text) {
  auto f = scan(text);
  if (!f) {
    ADD_FAILURE() << f.error().message;
    std::abort();
  }
  return std::move(*f);
}

/// A complete Part 21 file around `data` (the instances of one DATA section).
inline std::string make_file(const std::string& data, const std::string& newline = "\n") {
  std::string s = "ISO-10303-21;\nHEADER;\n/* a comment; with #1 = X(); inside */\n"
                  "FILE_DESCRIPTION(('test ''file'''),'2;1');\n"
                  "FILE_NAME('t.stp','2026-01-01T00:00:00',('me'),(''),'','','');\n"
                  "FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));\nENDSEC;\nDATA;\n" +
                  data + "\nENDSEC;\nEND-ISO-10303-21;\n";
  if (newline != "\n") {
    std::string out;
    for (char c : s) out += c == '\n' ? newline : std::string(1, c);
    return out;
  }
  return s;
}

inline std::filesystem::path corpus_dir() { return KNOTMARK_CORPUS_DIR; }

/// The corpus files, sorted; empty if the corpus is absent.
inline std::vector<std::filesystem::path> corpus_files() {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  if (!std::filesystem::is_directory(corpus_dir(), ec)) return files;
  for (const auto& e : std::filesystem::directory_iterator(corpus_dir()))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace knotmark::step::test
