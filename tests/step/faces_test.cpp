// Per-face verdicts of compare_geometry (docs/brep.md, "Face prints"): on the generated sample and
// on a corpus file with analytic faces, a marked copy keeps every face (identical or
// reparameterized only), renumbered and reordered entities change nothing, a moved plane is
// modified, a deleted face is missing; prints survive the registry's CBOR; assembly instances;
// the shape-only suspect read of `extract` reads the same mark as the full one.
#include <gtest/gtest.h>

#include <BRepPrimAPI_MakeBox.hxx>
#include <BRep_Builder.hxx>
#include <TopoDS_Compound.hxx>
#include <gp_Trsf.hxx>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "sample_suite.h"
#include "brep/face_print.h"
#include "knotmark/knotmark.h"
#include "knotmark/registry.h"
#include "step/face_edits.h"

namespace knotmark {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
void write_text(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

class FaceVerdicts : public test::SampleSuite<FaceVerdicts> {
 public:
  static constexpr const char* prefix = "knotmark-faces-";

 protected:

  // The cover read from `in`, and `in` marked into `out`.
  static Cover mark(const fs::path& in, const fs::path& out) {
    const std::string message = "face verdicts";
    const std::vector<std::uint8_t> payload(message.begin(), message.end());
    auto summary = embed_file(in, out, payload, key(), {});
    EXPECT_TRUE(summary) << summary.error().message;
    return summary ? summary->cover : Cover{};
  }
  static const SecretKey& key() {
    static const SecretKey k = generate_key();
    return k;
  }
  static GeometryComparison compare(const fs::path& suspect_path, const Cover& cover) {
    auto suspect = Suspect::read(suspect_path);
    EXPECT_TRUE(suspect) << suspect.error().message;
    if (!suspect) return {};
    auto g = compare_geometry(*suspect, cover);
    EXPECT_TRUE(g) << g.error().message;
    return g ? *g : GeometryComparison{};
  }
};

/// The first cover face on a plane that is the only face on its PLANE entity.
std::optional<std::size_t> lone_plane(const CoverRecord& record) {
  const auto& faces = *record.faces;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (faces[i].kind != SurfaceKind::plane || faces[i].entity == 0) continue;
    const auto same_entity = std::count_if(faces.begin(), faces.end(), [&](const FacePrint& f) { return f.entity == faces[i].entity; });
    if (same_entity == 1) return i;
  }
  return std::nullopt;
}

/// The unit normal recorded in a plane's print (quanta of 1e-9).
std::array<double, 3> plane_normal(const FacePrint& f) {
  std::array<double, 3> n{double(f.surface[0]), double(f.surface[1]), double(f.surface[2])};
  const double len = std::hypot(n[0], n[1], n[2]);
  for (double& x : n) x /= len;
  return n;
}

std::size_t count(const GeometryComparison& g, FaceVerdict v) {
  return std::size_t(std::count_if(g.face_list.begin(), g.face_list.end(), [&](const FaceComparison& f) { return f.verdict == v; }));
}

// The faces verify compares: of an assembly (instance locations in the record), every instance
// of a part face on its own; else one per part face.
std::size_t compared_faces(const Cover& cover) {
  const auto& p = cover.record.primitives;
  if (std::none_of(p.begin(), p.end(), [](const PrimitiveRecord& r) { return !r.instances.empty(); }))
    return cover.record.faces->size();
  std::size_t n = 0;
  for (const FacePrint& f : *cover.record.faces) n += f.instances;
  return n;
}

// Given a marked copy, every face is identical or reparameterized only.
void expect_every_face_kept(const GeometryComparison& g, const Cover& cover) {
  ASSERT_TRUE(g.faces_compared);
  ASSERT_TRUE(cover.record.faces);
  EXPECT_EQ(g.faces.identical + g.faces.reparameterized, compared_faces(cover));
  EXPECT_EQ(g.faces.modified, 0u);
  EXPECT_EQ(g.faces.missing, 0u);
  EXPECT_EQ(g.faces.added, 0u);
  EXPECT_EQ(g.face_list.size(), compared_faces(cover));
  EXPECT_TRUE(g.same_geometry());
  for (const FaceComparison& f : g.face_list)
    if (f.verdict != FaceVerdict::identical && f.verdict != FaceVerdict::reparameterized)
      ADD_FAILURE() << "cover face " << *f.cover_face << " (" << to_string(f.kind) << "): " << to_string(f.verdict)
                    << ": " << f.why;
}

TEST_F(FaceVerdicts, MarkedSampleKeepsEveryFace) {
  const Cover cover = mark(sample(), path("marked.step"));
  ASSERT_TRUE(cover.record.faces);
  const auto& faces = *cover.record.faces;
  ASSERT_EQ(faces.size(), 14u);  // 12 lofted B-spline sides, 2 planar caps
  EXPECT_EQ(std::count_if(faces.begin(), faces.end(), [](const FacePrint& f) { return f.kind == SurfaceKind::bspline; }), 12);
  EXPECT_EQ(std::count_if(faces.begin(), faces.end(), [](const FacePrint& f) { return f.kind == SurfaceKind::plane; }), 2);
  const GeometryComparison g = compare(path("marked.step"), cover);
  expect_every_face_kept(g, cover);
  // The mark reparameterizes the sides that carry slots; it never touches the caps.
  EXPECT_GT(g.faces.reparameterized, 0u);
  for (const FaceComparison& f : g.face_list)
    if (f.kind == SurfaceKind::plane) {
      EXPECT_EQ(f.verdict, FaceVerdict::identical);
    }

  // The cover against itself: all identical.
  const GeometryComparison self = compare(sample(), cover);
  EXPECT_EQ(self.faces.identical, faces.size());
}

// Given the marked sample with every real rounded to 10 significant digits (a re-export with
// fewer digits: most net fingerprints change), every face is still found the same by the
// tolerant step, and no slotted net counts as added.
// The settings of the embed travel in the cover's record: extract and compare_geometry read the
// mark with them, whatever the defaults are.
TEST_F(FaceVerdicts, ExtractionReadsWithTheSettingsOfTheRecord) {
  MarkOptions options;
  options.settings = {6, 0.002, 0.02, 64, 0.0};
  const std::string message = "hi";
  auto summary = embed_file(sample(), path("settings.step"), std::vector<std::uint8_t>(message.begin(), message.end()),
                            key(), options);
  ASSERT_TRUE(summary) << summary.error().message;
  EXPECT_TRUE(summary->check.passed) << summary->check.summary;
  EXPECT_EQ(summary->cover.record.settings, options.settings);
  auto suspect = Suspect::read(path("settings.step"));
  ASSERT_TRUE(suspect) << suspect.error().message;
  auto read = extract(*suspect, summary->cover, key());
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(std::string(read->decoded.payload.begin(), read->decoded.payload.end()), message);
  EXPECT_EQ(read->decoded.erasures, 0u);
  auto g = compare_geometry(*suspect, summary->cover);
  ASSERT_TRUE(g) << g.error().message;
  EXPECT_TRUE(g->same_geometry());
  EXPECT_EQ(g->modified, 0u);
  // The same cover with the default settings in its record reads no mark
  Cover defaults = summary->cover;
  defaults.record.settings = {};
  EXPECT_FALSE(extract(*suspect, defaults, key()));
}

// `extract` reads the suspect without entity ids or file information (SuspectUse::extract); the
// registry lookup keys and every slot's reading must be those of the full read.
TEST_F(FaceVerdicts, ShapeOnlySuspectReadsTheSameMark) {
  const Cover cover = mark(sample(), path("shape_only.step"));
  auto full = Suspect::read(path("shape_only.step"), SuspectUse::verify);
  auto lean = Suspect::read(path("shape_only.step"), SuspectUse::extract);
  ASSERT_TRUE(full) << full.error().message;
  ASSERT_TRUE(lean) << lean.error().message;
  EXPECT_FALSE(full->fingerprints().empty());
  EXPECT_EQ(lean->fingerprints(), full->fingerprints());
  EXPECT_EQ(lean->structure_keys(), full->structure_keys());
  auto a = extract(*full, cover, key());
  auto b = extract(*lean, cover, key());
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(std::string(b->decoded.payload.begin(), b->decoded.payload.end()), "face verdicts");
  EXPECT_EQ(b->decoded.payload, a->decoded.payload);
  ASSERT_EQ(b->evidence.size(), a->evidence.size());
  for (std::size_t i = 0; i < a->evidence.size(); ++i) {
    SCOPED_TRACE("slot " + std::to_string(i));
    EXPECT_EQ(b->evidence[i].symbol, a->evidence[i].symbol);
    EXPECT_EQ(b->evidence[i].erasure, a->evidence[i].erasure);
    EXPECT_EQ(b->evidence[i].offset_rel, a->evidence[i].offset_rel);
    EXPECT_EQ(b->evidence[i].residual, a->evidence[i].residual);
  }
}

TEST_F(FaceVerdicts, RoundedRealsChangeNoFace) {
  const Cover cover = mark(sample(), path("marked-10.step"));
  write_text(path("rounded.step"), test::round_reals(read_text(path("marked-10.step")), 10));
  ASSERT_NE(read_text(path("rounded.step")), read_text(path("marked-10.step")));
  const GeometryComparison g = compare(path("rounded.step"), cover);
  expect_every_face_kept(g, cover);
  EXPECT_EQ(g.added, 0u);
  EXPECT_EQ(g.missing, 0u);
}

// The counts at the head of a B-spline print are the net's: degrees and pole counts, sorted.
TEST_F(FaceVerdicts, BsplinePrintsCarryTheNetsDegreesAndPoleCounts) {
  auto read = read_cover(sample());
  ASSERT_TRUE(read) << read.error().message;
  std::size_t checked = 0;
  for (const FacePrint& f : *read->record.faces) {
    if (f.kind != SurfaceKind::bspline || !f.primitive) continue;
    const PrimitiveRecord& p = read->record.primitives[*f.primitive];
    const std::pair<std::int64_t, std::int64_t> u{p.u.degree, std::int64_t(p.u.pole_count() - p.repeated_u)},
        v{p.v.degree, std::int64_t(p.v.pole_count() - p.repeated_v)};
    const auto& [a, b] = std::minmax(u, v);
    EXPECT_EQ((std::vector<std::int64_t>(f.surface.begin(), f.surface.begin() + 4)),
              (std::vector<std::int64_t>{a.first, a.second, b.first, b.second}));
    EXPECT_EQ(f.net, p.fingerprint);
    ++checked;
  }
  EXPECT_EQ(checked, 12u);
}

TEST_F(FaceVerdicts, RenumberedAndReorderedEntitiesChangeNoFace) {
  const Cover cover = mark(sample(), path("marked-r.step"));
  write_text(path("renumbered.step"), test::renumber_and_reverse(read_text(path("marked-r.step")), 100000));
  const GeometryComparison g = compare(path("renumbered.step"), cover);
  expect_every_face_kept(g, cover);
  EXPECT_GT(g.faces.reparameterized, 0u);
  // The suspect's entity numbers are its own.
  for (const FaceComparison& f : g.face_list) EXPECT_GT(f.suspect_entity, 100000u);
}

TEST_F(FaceVerdicts, AMovedPlaneIsModifiedAndNothingElse) {
  const Cover cover = mark(sample(), path("marked-m.step"));
  const auto plane = lone_plane(cover.record);
  ASSERT_TRUE(plane);
  const FacePrint& p = (*cover.record.faces)[*plane];
  write_text(path("moved.step"), test::move_plane(read_text(path("marked-m.step")), p.entity, plane_normal(p),
                                                  1e-3 * cover.record.model_size));
  const GeometryComparison g = compare(path("moved.step"), cover);
  ASSERT_TRUE(g.faces_compared);
  EXPECT_EQ(g.faces.modified, 1u);
  EXPECT_EQ(g.faces.missing, 0u);
  EXPECT_EQ(g.faces.added, 0u);
  EXPECT_EQ(g.faces.identical + g.faces.reparameterized, cover.record.faces->size() - 1);
  EXPECT_FALSE(g.same_geometry());
  const auto modified = std::find_if(g.face_list.begin(), g.face_list.end(),
                                     [](const FaceComparison& f) { return f.verdict == FaceVerdict::modified; });
  ASSERT_NE(modified, g.face_list.end());
  EXPECT_EQ(modified->cover_face, plane);
  EXPECT_EQ(modified->kind, SurfaceKind::plane);
  EXPECT_EQ(modified->cover_entity, p.entity);
  EXPECT_EQ(modified->why, "surface differs");
}

TEST_F(FaceVerdicts, ADeletedFaceIsMissing) {
  const Cover cover = mark(sample(), path("marked-d.step"));
  const auto plane = lone_plane(cover.record);
  ASSERT_TRUE(plane);
  write_text(path("deleted.step"), test::delete_face_on(read_text(path("marked-d.step")), (*cover.record.faces)[*plane].entity));
  const GeometryComparison g = compare(path("deleted.step"), cover);
  ASSERT_TRUE(g.faces_compared);
  EXPECT_EQ(g.faces.missing, 1u);
  EXPECT_EQ(g.faces.modified, 0u);
  EXPECT_EQ(g.faces.added, 0u);
  EXPECT_EQ(count(g, FaceVerdict::missing), 1u);
  EXPECT_EQ(g.face_list[*plane].verdict, FaceVerdict::missing);
  EXPECT_FALSE(g.face_list[*plane].suspect_face);
  EXPECT_FALSE(g.same_geometry());
}

TEST_F(FaceVerdicts, PrintsSurviveTheRegistryAndOldRecordsHaveNone) {
  auto read = read_cover(sample());
  ASSERT_TRUE(read) << read.error().message;
  const CoverRecord& record = read->record;
  ASSERT_TRUE(record.faces);
  auto back = deserialize_record(serialize(record));
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_TRUE(back->faces);
  ASSERT_EQ(back->faces->size(), record.faces->size());
  for (std::size_t i = 0; i < record.faces->size(); ++i) {
    const FacePrint &a = (*record.faces)[i], &b = (*back->faces)[i];
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.surface, b.surface);
    EXPECT_EQ(a.net, b.net);
    EXPECT_EQ(a.parameters, b.parameters);
    EXPECT_EQ(a.edges, b.edges);
    EXPECT_EQ(a.vertices, b.vertices);
    EXPECT_EQ(a.vertex_moments, b.vertex_moments);
    EXPECT_EQ(a.instances, b.instances);
    EXPECT_EQ(a.entity, b.entity);
    EXPECT_EQ(a.primitive, b.primitive);
  }
  for (std::size_t i = 0; i < record.primitives.size(); ++i) {
    EXPECT_EQ(back->primitives[i].anchor, record.primitives[i].anchor);
    EXPECT_EQ(back->primitives[i].repeated_u, record.primitives[i].repeated_u);
  }
  std::cout << "[ measure ] sample cover record: " << serialize(record).size() << " bytes, of which face prints "
            << serialize(record).size() - [&] { CoverRecord r = record; r.faces.reset(); return serialize(r).size(); }()
            << " for " << record.faces->size() << " faces\n";

  // A record without face prints (as format 1 wrote them) loads, and verify has no face verdicts.
  Cover old = *read;
  old.record.faces.reset();
  auto loaded = deserialize_record(serialize(old.record));
  ASSERT_TRUE(loaded);
  EXPECT_FALSE(loaded->faces);
  old.record = *loaded;
  const GeometryComparison g = compare(sample(), old);
  EXPECT_FALSE(g.faces_compared);
  EXPECT_TRUE(g.face_list.empty());
  EXPECT_TRUE(g.same_geometry());
}

// Given two placed instances of one box, each face TShape is printed once with 2 instances, in
// the part's frame; one instance alone has the same prints with 1 instance.
TEST(FacePrints, AssemblyInstancesCountOnceWithTheirNumber) {
  const TopoDS_Shape box = BRepPrimAPI_MakeBox(10.0, 20.0, 30.0).Shape();
  gp_Trsf shift;
  shift.SetTranslation(gp_Vec(100, 0, 0));
  TopoDS_Compound two;
  BRep_Builder b;
  b.MakeCompound(two);
  b.Add(two, box);
  b.Add(two, box.Moved(TopLoc_Location(shift)));
  const double size = 100.0;
  const auto assembly = brep::print_faces(two, size);
  const auto single = brep::print_faces(box, size);
  ASSERT_EQ(assembly.size(), 6u);
  ASSERT_EQ(single.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(assembly[i].print.instances, 2u);
    EXPECT_EQ(single[i].print.instances, 1u);
    EXPECT_EQ(assembly[i].print.surface, single[i].print.surface);
    EXPECT_EQ(assembly[i].print.vertex_moments, single[i].print.vertex_moments);
    EXPECT_EQ(assembly[i].print.kind, SurfaceKind::plane);
    EXPECT_EQ(assembly[i].print.edges, 4u);
    EXPECT_EQ(assembly[i].print.vertices, 4u);
  }
  std::vector<FacePrint> a, s;
  for (const auto& f : assembly) a.push_back(f.print);
  for (const auto& f : single) s.push_back(f.print);
  const auto pairs = brep::match_faces(a, s);
  ASSERT_EQ(pairs.size(), 6u);
  for (const auto& p : pairs) {
    EXPECT_TRUE(p.same);
    EXPECT_EQ(p.suspect, p.cover);
  }
}

// Given prints that differ only by re-export rounding (a few quanta, a flipped normal), they
// pair as the same face; beyond the face tolerance (1e-5 of the model size, extraction's net
// matching tolerance) they are a modified face.
TEST(FacePrints, RoundingIsToleratedAndRealChangesAreNot) {
  FacePrint plane;
  plane.kind = SurfaceKind::plane;
  plane.surface = {0, 0, 1000000000, 5000};
  plane.edges = plane.vertices = 4;
  plane.vertex_moments = {10, 20, 5000, 700};
  FacePrint noisy = plane;
  noisy.surface = {0, 0, -1000000000, -5003};  // the same plane, normal the other way, 3 quanta off
  noisy.vertex_moments[0] += 2;
  FacePrint moved = plane;
  moved.surface[3] += 100000;  // 1e-4 of the model size
  const std::vector<FacePrint> cover{plane};
  const auto same = brep::match_faces(cover, std::vector<FacePrint>{noisy});
  ASSERT_EQ(same.size(), 1u);
  EXPECT_TRUE(same[0].same);
  const auto differs = brep::match_faces(cover, std::vector<FacePrint>{moved});
  ASSERT_EQ(differs.size(), 1u);
  EXPECT_FALSE(differs[0].same);
  EXPECT_EQ(differs[0].suspect, 0u);
  EXPECT_EQ(differs[0].why, "surface differs");
  // Nothing at the same place: missing and added.
  FacePrint elsewhere = moved;
  elsewhere.vertex_moments = {900000, 0, 0, 700};
  const auto apart = brep::match_faces(cover, std::vector<FacePrint>{elsewhere});
  ASSERT_EQ(apart.size(), 2u);
  EXPECT_FALSE(apart[0].suspect);
  EXPECT_FALSE(apart[1].cover);
}

// A corpus file with planes and cylinders as well as B-spline faces.
class FaceVerdictsOnARealFile : public FaceVerdicts {};

TEST_F(FaceVerdictsOnARealFile, MarkedMovedAndDeleted) {
  const fs::path file = fs::path(KNOTMARK_CORPUS_DIR) / "occt__bug32596_abc_0_13.step";
  if (!fs::exists(file)) GTEST_SKIP() << "corpus file absent: " << file;
  const Cover cover = mark(file, path("real-marked.step"));
  ASSERT_TRUE(cover.record.faces);
  const auto& faces = *cover.record.faces;
  const auto analytic = std::count_if(faces.begin(), faces.end(), [](const FacePrint& f) {
    return f.kind == SurfaceKind::plane || f.kind == SurfaceKind::cylinder || f.kind == SurfaceKind::cone;
  });
  EXPECT_GT(analytic, 10);
  expect_every_face_kept(compare(path("real-marked.step"), cover), cover);

  const auto plane = lone_plane(cover.record);
  ASSERT_TRUE(plane);
  const FacePrint& p = faces[*plane];
  write_text(path("real-moved.step"), test::move_plane(read_text(path("real-marked.step")), p.entity, plane_normal(p),
                                                       1e-3 * cover.record.model_size));
  const GeometryComparison moved = compare(path("real-moved.step"), cover);
  EXPECT_EQ(moved.faces.modified, 1u);
  EXPECT_EQ(moved.faces.missing + moved.faces.added, 0u);
  EXPECT_EQ(moved.face_list[*plane].verdict, FaceVerdict::modified);

  write_text(path("real-deleted.step"), test::delete_face_on(read_text(path("real-marked.step")), p.entity));
  const GeometryComparison deleted = compare(path("real-deleted.step"), cover);
  EXPECT_EQ(deleted.faces.missing, 1u);
  EXPECT_EQ(deleted.faces.modified + deleted.faces.added, 0u);
  EXPECT_EQ(deleted.face_list[*plane].verdict, FaceVerdict::missing);
}

// Given an assembly whose parts are used several times (pyocccore as1: 31 of 53 part faces in up
// to 8 instances, 160 faces in the model), a marked copy keeps every instance's faces, and a copy
// with one instance fewer (its CONTEXT_DEPENDENT_SHAPE_REPRESENTATION deleted) has that instance's
// faces missing (each instance is compared on its own), none modified or added.
TEST_F(FaceVerdictsOnARealFile, AnAssemblyWithOneInstanceFewer) {
  const fs::path file = fs::path(KNOTMARK_CORPUS_DIR) / "pyocccore__as1-oc-214.stp";
  if (!fs::exists(file)) GTEST_SKIP() << "corpus file absent: " << file;
  const Cover cover = mark(file, path("as1-marked.step"));
  ASSERT_TRUE(cover.record.faces);
  const auto& faces = *cover.record.faces;
  EXPECT_GT(std::count_if(faces.begin(), faces.end(), [](const FacePrint& f) { return f.instances > 1; }), 0);
  expect_every_face_kept(compare(path("as1-marked.step"), cover), cover);

  std::string text = read_text(path("as1-marked.step"));
  const std::size_t at = text.find("CONTEXT_DEPENDENT_SHAPE_REPRESENTATION");
  ASSERT_NE(at, std::string::npos);
  const std::size_t begin = text.rfind('\n', at) + 1, end = text.find(';', at) + 1;
  text.erase(begin, end - begin);
  write_text(path("as1-fewer.step"), text);
  const GeometryComparison g = compare(path("as1-fewer.step"), cover);
  EXPECT_GT(g.faces.missing, 0u);
  EXPECT_EQ(g.faces.modified + g.faces.added, 0u);
  EXPECT_EQ(g.faces.identical + g.faces.reparameterized + g.faces.missing, compared_faces(cover));
  for (const FaceComparison& f : g.face_list)
    if (f.verdict == FaceVerdict::missing) {
      EXPECT_GT(faces[*f.cover_face].instances, 1u);
    }
}

}  // namespace
}  // namespace knotmark
