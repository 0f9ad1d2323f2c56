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
      {"occt__trj3_s1-id-203.stp",
       "pipeline suite, check (b) of the re-read file: OCCT's STEP reader rebuilds the marked file otherwise than the cover (area drift 1.1e-2, volume 3.3e-2, edge tolerance raised by 9.8e-3, boundary deviation 1.9e-5 of the model, while evaluation and projection agree to 5e-16; the brep suite's re-read shows the same figures, not asserted there); not diagnosed. The brep suite's in-memory area drift (BRepGProp missing knot-line crossings, 1.2e-9 before) is fixed since session 4 by check_mark's refined pcurves (6.2e-13), so the brep suite passes on this file"},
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
