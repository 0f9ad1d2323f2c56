// knotmark verify of a MOVED assembly (issue 7): an assembly whose parts are placed several times,
// marked, then moved as a whole (the robustness suite's `similarity`, mm -> inch, and a rigid
// motion), verifies as an unaltered copy (exit 0), every instance's faces and nets present; one
// instance's face deleted, or one pole of one instance moved by 1e-3 of the model size, after the
// motion, is still an altered copy (exit 5). Run on a generated assembly (two placements of the
// sample duct, a B-spline part) and on the corpus's two "as1" assemblies.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <BRepBuilderAPI_Transform.hxx>
#include <BRepTools_ReShape.hxx>
#include <BRep_Tool.hxx>
#include <Geom_BSplineSurface.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IFSelect_ShareOut.hxx>
#include <STEPControl_Reader.hxx>
#include <STEPControl_Writer.hxx>
#include <StepSelect_FloatFormat.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <gp_Ax1.hxx>
#include <XSControl_WorkSession.hxx>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <numbers>

#include "attacks.h"
#include "knotmark/knotmark.h"
#include "marked_cover.h"
#include "run.h"
#include "shape_edits.h"

namespace knotmark::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// How far the re-read of a marked file may raise an edge or vertex tolerance, as a fraction of
/// the model size: far below any tolerance that decides topology, above what the reader's
/// recomputation of tolerances leaves on the corpus assemblies.
constexpr double reread_tolerance_rel = 1e-12;

/// The rigid part of the robustness suite's mm -> inch motion (attacks.cpp, mm_to_inch_motion):
/// 0.7 rad about (1, 2, 3), then a translation; no scale.
gp_Trsf rigid_motion() {
  gp_Trsf rotation, translation;
  rotation.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(1, 2, 3)), 0.7);
  translation.SetTranslation(gp_Vec(12.5, -40.0, 7.25));
  return translation * rotation;
}

TopoDS_Shape read_shape(const fs::path& file) {
  STEPControl_Reader reader;
  if (reader.ReadFile(file.c_str()) != IFSelect_RetDone) throw std::runtime_error("cannot read " + file.string());
  reader.TransferRoots();
  return reader.OneShape();
}

/// STEPControl_Writer with 17-digit reals, as the robustness suite writes its moved copies.
void write_shape(const TopoDS_Shape& shape, const fs::path& file) {
  STEPControl_Writer writer;
  ASSERT_EQ(writer.Transfer(shape, STEPControl_AsIs), IFSelect_RetDone);
  Handle(StepSelect_FloatFormat) format = new StepSelect_FloatFormat();
  format->SetFormat("%#.17G");
  format->SetZeroSuppress(Standard_False);
  format->SetFormatForRange("", 0., 0.);
  writer.WS()->AddItem(format);
  ASSERT_TRUE(writer.WS()->SetAppliedModifier(format, writer.WS()->ShareOut()));
  ASSERT_EQ(writer.Write(file.c_str()), IFSelect_RetDone);
}

/// The motion applied with BRepBuilderAPI_Transform: `copy` moves the geometry of every instance
/// (as the similarity attack does); without it a rigid motion only changes the root's location,
/// and the instances keep sharing their part.
void rigid(const fs::path& marked, const fs::path& out, bool copy) {
  BRepBuilderAPI_Transform transform(read_shape(marked), rigid_motion(), copy);
  ASSERT_TRUE(transform.IsDone());
  write_shape(transform.Shape(), out);
}

/// The face TShapes of `shape` with how many located occurrences each has.
std::map<const TopoDS_TShape*, int> face_occurrences(const TopoDS_Shape& shape) {
  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  std::map<const TopoDS_TShape*, int> count;
  for (int i = 1; i <= faces.Extent(); ++i) ++count[faces(i).TShape().get()];
  return count;
}

/// `moved` with its first B-spline face that occurs once (a single instance's face) removed.
void delete_one_instance_face(const fs::path& moved, const fs::path& out) {
  const TopoDS_Shape shape = read_shape(moved);
  const auto count = face_occurrences(shape);
  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  for (int i = 1; i <= faces.Extent(); ++i) {
    const TopoDS_Face f = TopoDS::Face(faces(i));
    if (count.at(f.TShape().get()) != 1) continue;
    if (Handle(Geom_BSplineSurface)::DownCast(BRep_Tool::Surface(f)).IsNull()) continue;
    Handle(BRepTools_ReShape) reshape = new BRepTools_ReShape();
    reshape->Remove(f);
    write_shape(reshape->Apply(shape), out);
    return;
  }
  FAIL() << "no B-spline face of a single instance in " << moved;
}

class VerifyMovedAssembly : public MarkedCover {
 protected:
  /// Marks `cover_file` (registry too) and checks the marked shape; false (with a failure) if not.
  bool mark(const fs::path& cover_file) {
    if (!mark_cover(cover_file, "assembly")) return false;
    // The re-read of a real file recomputes some edge tolerances (pyocccore as1: 4e-14 higher).
    expect_same_shape(cover_file, marked(), reread_tolerance_rel * cover_.record.model_size);
    // An assembly: some part placed more than once, and instance locations in the record.
    EXPECT_TRUE(std::any_of(cover_.record.faces->begin(), cover_.record.faces->end(),
                            [](const FacePrint& f) { return f.instances > 1; }));
    EXPECT_TRUE(std::any_of(cover_.record.primitives.begin(), cover_.record.primitives.end(),
                            [](const PrimitiveRecord& p) { return p.instances.size() > 1; }));
    return true;
  }
  /// The cover's faces in the model: a part face placed N times is N faces.
  std::size_t model_faces() const {
    std::size_t n = 0;
    for (const FacePrint& f : *cover_.record.faces) n += f.instances;
    return n;
  }
  /// The primitives reported by verify's counts: the slotted ones (unmarked nets count only when
  /// missing or added).
  std::size_t slotted_primitives() const { return cover_.record.primitives.size(); }

  json verify(const fs::path& suspect, bool registry, int code) {
    const Ran r = knotmark({"verify", suspect.string(), registry ? "--registry" : "--original",
                            registry ? db().string() : cover_file_.string(), "--key", key_, "--json"});
    EXPECT_EQ(r.code, code) << r.out << r.err;
    const json j = json::parse(r.out, nullptr, false);
    if (j.is_discarded()) ADD_FAILURE() << "no JSON: " << r.out << r.err;
    return j.is_discarded() ? json::object() : j;
  }

  /// Exit 0 with the original and with the registry: every instance's faces identical or
  /// reparameterized, every net of the record present, nothing added.
  void expect_unaltered(const fs::path& suspect) {
    for (bool registry : {false, true}) {
      SCOPED_TRACE(registry ? "--registry" : "--original");
      const json j = verify(suspect, registry, 0);
      ASSERT_TRUE(j.contains("faces")) << j.dump();
      EXPECT_EQ(j["verdict"], "marked_identical") << j.dump();
      const json& f = j["faces"];
      EXPECT_EQ(f["identical"].get<std::size_t>() + f["reparameterized"].get<std::size_t>(), model_faces()) << f.dump();
      const json& p = j["primitives"];
      EXPECT_EQ(p["identical"].get<std::size_t>() + p["reparameterized"].get<std::size_t>(), slotted_primitives()) << p.dump();
      for (const char* bad : {"modified", "missing", "added"}) {
        EXPECT_EQ(f[bad].get<int>(), 0) << bad << ": " << f.dump();
        EXPECT_EQ(p[bad].get<int>(), 0) << bad << ": " << p.dump();
      }
    }
  }

  /// Exit 5, "marked_modified", with at least one face reported `verdict`.
  void expect_altered(const fs::path& suspect, const char* verdict) {
    const json j = verify(suspect, false, 5);
    ASSERT_TRUE(j.contains("faces")) << j.dump();
    EXPECT_EQ(j["verdict"], "marked_modified") << j.dump();
    EXPECT_GE(j["faces"][verdict].get<int>(), 1) << j["faces"].dump();
  }

  /// The similarity attack, then: unaltered; one instance's B-spline face deleted; one pole of one
  /// instance's slotted surface moved by 1e-3 of the model size.
  void expect_similarity_verdicts(bool check_motion) {
    const fs::path moved = dir_ / "similarity.step";
    const robust::Attack* a = robust::find_attack("similarity");
    ASSERT_NE(a, nullptr);
    auto done = a->apply({marked(), cover_file_, 1}, moved);
    ASSERT_TRUE(done) << done.error().message;
    {
      SCOPED_TRACE("similarity");
      expect_unaltered(moved);
      if (check_motion) {
        const json s = verify(moved, false, 0)["similarity"];
        ASSERT_TRUE(s.is_object());
        EXPECT_NEAR(s["scale"].get<double>(), 1.0 / 25.4, 1e-9);
        EXPECT_NEAR(s["angle_deg"].get<double>(), 0.7 * 180.0 / std::numbers::pi, 1e-6);
      }
    }
    {
      SCOPED_TRACE("similarity, then one instance's face deleted");
      const fs::path deleted = dir_ / "similarity-deleted.step";
      delete_one_instance_face(moved, deleted);
      expect_altered(deleted, "missing");
    }
    {
      SCOPED_TRACE("similarity, then one pole of one instance moved by 1e-3 of the model size");
      // The moved copy gives each instance its own surfaces: read it as a cover to find one.
      auto moved_cover = read_cover(moved);
      ASSERT_TRUE(moved_cover) << moved_cover.error().message;
      std::uint64_t surface = 0;
      for (const FacePrint& f : *moved_cover->record.faces)
        if (f.kind == SurfaceKind::bspline && f.primitive && f.instances == 1) {
          surface = f.entity;
          break;
        }
      ASSERT_NE(surface, 0u);
      const fs::path edited = dir_ / "similarity-pole.step";
      std::ofstream(edited, std::ios::binary)
          << move_one_pole(read_text(moved), surface, 1e-3 * moved_cover->record.model_size);
      const json j = verify(edited, false, 5);
      EXPECT_EQ(j["verdict"], "marked_modified") << j.dump();
      EXPECT_GE(j["faces"]["modified"].get<int>() + j["faces"]["missing"].get<int>(), 1) << j["faces"].dump();
    }
  }

  /// A rigid motion, the geometry moved (copy) and the root location moved (no copy): unaltered.
  void expect_rigid_unaltered() {
    for (bool copy : {true, false}) {
      SCOPED_TRACE(copy ? "rigid, geometry moved" : "rigid, location moved");
      const fs::path moved = dir_ / (copy ? "rigid-copy.step" : "rigid-located.step");
      rigid(marked(), moved, copy);
      expect_unaltered(moved);
      const json s = verify(moved, false, 0)["similarity"];
      if (s.is_object()) {
        EXPECT_NEAR(s["scale"].get<double>(), 1.0, 1e-9);
      }
    }
  }

};

// Two placements of the generated sample duct (a B-spline part) in one XDE assembly.
TEST_F(VerifyMovedAssembly, GeneratedAssemblyMovedVerifiesAndAlterationsAreFound) {
  const fs::path assembly = dir_ / "two-ducts.step";
  auto written = robust::write_instanced(sample_model(), assembly, 2);
  ASSERT_TRUE(written) << written.error().message;
  ASSERT_TRUE(mark(assembly));
  for (const FacePrint& f : *cover_.record.faces) EXPECT_EQ(f.instances, 2u);  // one part, placed twice
  expect_unaltered(marked());
  expect_similarity_verdicts(true);
  expect_rigid_unaltered();
}

class VerifyMovedCorpusAssembly : public VerifyMovedAssembly, public ::testing::WithParamInterface<const char*> {};

// pyocccore as1-oc: the registration found is the true motion. occt trj8_as1: the assembly is
// symmetric, and geometry registers it as well under another rotation (the MAC decides for
// extract; for verify every face and net agrees either way), so the motion is not checked.
TEST_P(VerifyMovedCorpusAssembly, MovedVerifiesAndAlterationsAreFound) {
  const fs::path file = corpus_dir() / GetParam();
  if (!fs::exists(file)) GTEST_SKIP() << "corpus file absent: " << file;
  ASSERT_TRUE(mark(file));
  expect_unaltered(marked());
  expect_similarity_verdicts(std::string(GetParam()).starts_with("pyocccore"));
  expect_rigid_unaltered();
}

INSTANTIATE_TEST_SUITE_P(Files, VerifyMovedCorpusAssembly,
                         ::testing::Values("pyocccore__as1-oc-214.stp", "occt__trj8_as1-tu-214.stp"),
                         [](const auto& param) {
                           std::string name = param.param;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
}  // namespace knotmark::testing
