#pragma once
// Corpus files on which a mark is known to fall short today, with the diagnosed (or, where said,
// suspected) cause; docs/pipeline.md "Known limits" lists the same files. The corpus tests apply
// every check to every file; on a file listed here a failed check is reported as a skip that
// names the cause and the failures, on any other file it fails the test. A listed file that
// passes is simply a pass, so fixing a cause never breaks a test: then delete its line.

#include <map>
#include <string>

namespace knotmark::corpus {

inline const std::map<std::string, std::string>& corpus_known_defects() {
  static const std::map<std::string, std::string> defects = {
  };
  return defects;
}

/// The cause if `file` is listed, else nullptr.
inline const std::string* known_defect(const std::string& file) {
  const auto& d = corpus_known_defects();
  const auto it = d.find(file);
  return it == d.end() ? nullptr : &it->second;
}

}  // namespace knotmark::corpus
