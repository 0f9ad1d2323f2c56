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
       "brep suite (every slot marked): OCCT's BRepGProp integrates the COVER's faces 41 and 45 wrongly, by 1.3e-8 and 1.4e-8 of the face at every eps down to 1e-14 (1.2e-9 of the model, noise 5e-10), while the marked faces integrate within 1e-13 and 6e-11 of an independent quadrature that gives cover = stego to 1e-15: BRepGProp_Gauss cuts the boundary integral only at a pcurve's own knots, with a Gauss order from its degree, and the cover's degree-3 hole pcurve crosses the C1 surface's knot lines inside its spans (docs/brep.md, 'Area drift of a marked face'); the pipeline's paired quadrature (check_marked_model) integrates cover and stego at the same boundary parameters and sees no drift (knotmark embed, 3 keys: 0 slots unmarked)"},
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
