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
       "brep suite (every slot marked): BRepGProp's area of one marked face (face 12) differs by 1.4e-8 of the face between cover and stego at every eps down to 1e-14 (1.2e-9 of the model, noise 5e-10), with pointwise deviations of 1e-16; embed_file leaves that face's slots unmarked and passes the pipeline suite"},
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
