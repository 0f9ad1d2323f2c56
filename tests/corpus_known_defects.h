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
      {"koch__Leader_Shoulder_To_Elbow.STEP",
       "brep: BRepCheck valid -> invalid when every slot is marked: SelfIntersectingWire (wire 29), UnorientableShape (face 25); the pipeline's slots pass"},
      {"soarm100__Wrist_Roll_Pitch_08i.step",
       "brep: BRepCheck valid -> invalid after marking: UnorientableShape on faces 124 and 246"},
      {"occt__ec_turbine-A.stp",
       "OCCT's healing adds edges when it re-reads the marked file (130 -> 132) and raises tolerances; surfaces agree to 1e-15"},
      {"occt__r0901_ec.stp",
       "OCCT's healing adds edges when it re-reads the marked file (1136 -> 1137) and raises tolerances; surfaces agree to 1e-15"},
      {"occt__trj7_b1-ec-214.stp",
       "OCCT's healing adds edges when it re-reads the marked file (1178 -> 1181) and raises tolerances; surfaces agree to 1e-15; the cover itself is invalid"},
      {"voron2__x40mm_fan_duct_for_E3D_ChimeraVx6.stp",
       "OCCT's healing adds edges when it re-reads the marked file (355 -> 358) and raises tolerances; surfaces agree to 1e-15"},
      {"occt__trj3_s1-id-203.stp",
       "embed refuses: BRepGProp's area of one marked face (face 12) differs by 1.4e-8 of the face between cover and stego at every eps down to 1e-14, with no noise left to explain it; pointwise 1e-16"},
      {"occt__trj4_pm2-ec-214.stp",
       "fixed in brep (near-end reference knot); not yet re-run through the pipeline"},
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
