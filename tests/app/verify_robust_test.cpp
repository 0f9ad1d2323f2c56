// knotmark verify on attacked copies (issue 7): every real rounded to 10 or 8 significant digits,
// and the whole model moved and rescaled mm -> inch (the robustness suite's attacks), keep every
// face (exit 0); one pole moved by 1 % of the model size is still a modified face (exit 5) in
// both; a format-2 record (before the unmarked nets' matching data) still verifies.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "attacks.h"
#include "knotmark/knotmark.h"
#include "knotmark/registry.h"
#include "marked_cover.h"
#include "run.h"
#include "shape_edits.h"

namespace knotmark::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

/// The robustness suite's attack `id` on `marked` (original: the cover it was marked from).
void attack(const std::string& id, const fs::path& marked, const fs::path& original, const fs::path& out) {
  const robust::Attack* a = robust::find_attack(id);
  ASSERT_NE(a, nullptr) << id;
  auto done = a->apply({marked, original, 1}, out);
  ASSERT_TRUE(done) << id << ": " << done.error().message;
}

/// The verify report of `suspect` against `cover_file` (or the registry `db`), expecting `code`.
json verify(const fs::path& suspect, const std::string& source_flag, const fs::path& source, const std::string& key,
            int code) {
  const Ran r = knotmark({"verify", suspect.string(), source_flag, source.string(), "--key", key, "--json"});
  EXPECT_EQ(r.code, code) << r.out << r.err;
  try {
    return json::parse(r.out);
  } catch (const json::exception&) {
    ADD_FAILURE() << "no JSON: " << r.out << r.err;
    return json::object();
  }
}

/// Every face and every primitive kept: identical or reparameterized only.
void expect_everything_kept(const json& j, std::size_t faces) {
  EXPECT_EQ(j["verdict"], "marked_identical") << j.dump();
  const json& f = j["faces"];
  ASSERT_TRUE(f["available"].get<bool>()) << j.dump();
  EXPECT_EQ(f["identical"].get<std::size_t>() + f["reparameterized"].get<std::size_t>(), faces) << f.dump();
  for (const char* bad : {"modified", "missing", "added"}) {
    EXPECT_EQ(f[bad].get<int>(), 0) << bad << ": " << f.dump();
    EXPECT_EQ(j["primitives"][bad].get<int>(), 0) << bad << ": " << j["primitives"].dump();
  }
}

/// The face on `surface` (cover entity) reported modified, and nothing missing.
void expect_modified_face(const json& j, std::uint64_t surface) {
  EXPECT_EQ(j["verdict"], "marked_modified") << j.dump();
  const json& f = j["faces"];
  EXPECT_GE(f["modified"].get<int>(), 1) << f.dump();
  EXPECT_EQ(f["missing"].get<int>(), 0) << f.dump();
  const auto entry = std::find_if(f["non_identical"].begin(), f["non_identical"].end(), [&](const json& e) {
    return e["verdict"] == "modified" && e["cover_entity"] == surface;
  });
  EXPECT_NE(entry, f["non_identical"].end()) << "#" << surface << " not modified: " << f.dump();
}

/// The motion of the robustness suite's "similarity" attack (tests/robustness/attacks.cpp,
/// mm_to_inch_motion): scale 1/25.4, rotation 0.7 rad about (1, 2, 3).
void expect_mm_to_inch(const json& j) {
  const json& s = j["similarity"];
  ASSERT_TRUE(s.is_object()) << j.dump();
  EXPECT_NEAR(s["scale"].get<double>(), 1.0 / 25.4, 1e-9);
  EXPECT_NEAR(s["angle_deg"].get<double>(), 0.7 * 180.0 / std::numbers::pi, 1e-6);
  const double n = std::sqrt(14.0);
  EXPECT_NEAR(s["axis"][0].get<double>(), 1 / n, 1e-6);
  EXPECT_NEAR(s["axis"][1].get<double>(), 2 / n, 1e-6);
  EXPECT_NEAR(s["axis"][2].get<double>(), 3 / n, 1e-6);
}

class VerifyAttacked : public MarkedCover {
 protected:
  /// Marks `cover_file` into the test's registry; false (with a failure) if that fails.
  bool mark(const fs::path& cover_file) {
    if (!mark_cover(cover_file, "robust")) return false;
    for (const FacePrint& f : *cover_.record.faces)
      if (f.kind == SurfaceKind::bspline && f.primitive && f.instances == 1) {
        bspline_entity_ = f.entity;
        break;
      }
    return bspline_entity_ != 0;
  }
  /// The faces verify compares: of an assembly (instance locations in the record, e.g. m5stack
  /// C6LoRa) every instance of a part face on its own, else one per part face.
  std::size_t faces() const {
    const auto& p = cover_.record.primitives;
    if (std::none_of(p.begin(), p.end(), [](const PrimitiveRecord& r) { return !r.instances.empty(); }))
      return cover_.record.faces->size();
    std::size_t n = 0;
    for (const FacePrint& f : *cover_.record.faces) n += f.instances;
    return n;
  }

  /// (a), (b): the attacked copy keeps every face, with the original and with the registry.
  void expect_attack_keeps_everything(const std::string& id) {
    SCOPED_TRACE(id);
    const fs::path out = dir_ / (id + ".step");
    attack(id, marked(), cover_file_, out);
    for (bool registry : {false, true}) {
      SCOPED_TRACE(registry ? "--registry" : "--original");
      const json j = verify(out, registry ? "--registry" : "--original", registry ? db() : cover_file_, key_, 0);
      expect_everything_kept(j, faces());
      if (id == "similarity") expect_mm_to_inch(j);
      else EXPECT_TRUE(j["similarity"].is_null()) << j.dump();
    }
  }

  /// (c): one pole of one slotted B-spline surface moved by 1 % of the model size, then attacked.
  void expect_modified_face_found(const std::string& id) {
    SCOPED_TRACE(id);
    const fs::path edited = dir_ / "edited.step", out = dir_ / (id + "-edited.step");
    write_text(edited, move_one_pole(read_text(marked()), bspline_entity_, 0.01 * cover_.record.model_size));
    attack(id, edited, cover_file_, out);
    const json j = verify(out, "--original", cover_file_, key_, 5);
    expect_modified_face(j, bspline_entity_);
    if (id == "similarity") expect_mm_to_inch(j);
  }

  /// Whether one pole of the slotted surface moved by `fraction` of the model size, then the
  /// attack `id`, is a modified face (exit 5, that face modified) rather than kept (exit 0).
  bool pole_move_found(const std::string& id, double fraction) {
    const fs::path edited = dir_ / "edited.step", out = dir_ / (id + "-edited.step");
    write_text(edited, move_one_pole(read_text(marked()), bspline_entity_, fraction * cover_.record.model_size));
    attack(id, edited, cover_file_, out);
    const Ran r = knotmark({"verify", out.string(), "--original", cover_file_.string(), "--key", key_, "--json"});
    const json j = json::parse(r.out, nullptr, false);
    if (j.is_discarded() || !j.contains("faces")) return false;
    const json& f = j["faces"]["non_identical"];
    return r.code == 5 && std::any_of(f.begin(), f.end(), [&](const json& e) {
             return e["verdict"] == "modified" && e["cover_entity"] == bspline_entity_;
           });
  }

  /// (d) A registry record as format 2 wrote it (no settings, no "nets" beside "unmarked", no
  /// parameter values in the face prints) and one as format 1 (no faces either) still load and
  /// verify the marked copy.
  void expect_older_formats_verify() {
    json doc = json::from_cbor(serialize(cover_.record));
    ASSERT_EQ(doc["format"].get<int>(), 4);
    doc["format"] = 2;
    doc.erase("settings");  // the mark used the defaults older records are read with
    doc.erase("nets");
    for (json& f : doc["faces"])
      if (f.size() > 10) f.erase(10);
    json format1 = doc;
    format1["format"] = 1;
    format1.erase("faces");
    for (const auto& [format, old] : {std::pair{2, doc}, std::pair{1, format1}}) {
      SCOPED_TRACE("format " + std::to_string(format));
      auto record = deserialize_record(json::to_cbor(old));
      ASSERT_TRUE(record) << record.error().message;
      EXPECT_EQ(record->unmarked_nets.size(), cover_.record.unmarked_nets.size());
      for (const NetRecord& n : record->unmarked_nets) EXPECT_TRUE(n.sample_poles.empty());
      EXPECT_EQ(record->faces.has_value(), format == 2);
      const fs::path old_db = dir_ / ("format" + std::to_string(format) + ".db");
      {
        auto registry = Registry::open(old_db);
        ASSERT_TRUE(registry);
        ASSERT_TRUE(registry->add_cover(cover_.fingerprint, cover_.source_name, cover_.source_hash, *record));
      }
      const json j = verify(marked(), "--registry", old_db, key_, 0);
      EXPECT_EQ(j["verdict"], "marked_identical") << j.dump();
      EXPECT_EQ(j["faces"]["available"].get<bool>(), format == 2);
      if (format == 2) expect_everything_kept(j, faces());
    }
    // The current format keeps what the older ones lacked.
    auto now = deserialize_record(serialize(cover_.record));
    ASSERT_TRUE(now);
    for (const NetRecord& n : now->unmarked_nets) EXPECT_FALSE(n.sample_poles.empty());
  }

  std::uint64_t bspline_entity_ = 0;
};

TEST_F(VerifyAttacked, SampleRoundedAndMovedKeepsEveryFace) {
  ASSERT_TRUE(mark(sample_model()));
  for (const char* id : {"round10", "round8", "similarity"}) expect_attack_keeps_everything(id);
}

TEST_F(VerifyAttacked, SampleModifiedFaceIsFoundAfterRoundingAndMotion) {
  ASSERT_TRUE(mark(sample_model()));
  for (const char* id : {"round10", "round8", "similarity"}) expect_modified_face_found(id);
}

TEST_F(VerifyAttacked, CorpusFileRoundedMovedAndModified) {
  const fs::path file = corpus_dir() / "occt__bug32596_abc_0_13.step";
  if (!fs::exists(file)) GTEST_SKIP() << "corpus file absent: " << file;
  ASSERT_TRUE(mark(file));
  EXPECT_GT(cover_.record.unmarked_nets.size(), 0u);  // nets without slots, matched through the record's data
  for (const char* id : {"round8", "similarity"}) {
    expect_attack_keeps_everything(id);
    expect_modified_face_found(id);
  }
  expect_older_formats_verify();
}

// The smallest modification that verify still finds after rounding or motion: one pole of a
// slotted surface moved by 1e-3 of the model size is found; the ladder below it is printed (the
// sample duct: 3e-4 passes as the same face, since one pole moves the pole centroid by 1/N of
// that, inside the face tolerance of 1e-5 of the model size; the same before and after the
// periodic-form and anchor-tie fixes).
TEST_F(VerifyAttacked, SampleSmallestModificationFoundAfterRoundingAndMotion) {
  ASSERT_TRUE(mark(sample_model()));
  for (const char* id : {"round8", "similarity"}) {
    SCOPED_TRACE(id);
    EXPECT_TRUE(pole_move_found(id, 1e-3));
    double smallest = 1e-3;
    for (double f : {3e-4, 1e-4, 3e-5, 1e-5}) {
      if (!pole_move_found(id, f)) break;
      smallest = f;
    }
    std::printf("%s: smallest pole move found %g of the model size\n", id, smallest);
  }
}

// Corpus files whose rounded or moved copies verify with exit 0 only since these fixes, each
// still reporting a pole moved by 1 % of the model size as a modified face:
// bug24595 round8 (a surface read periodic in the cover, open in the rounded copy: its closed
// form is compared), m5stack C6LoRa round8 (two nets 1e-4 apart on a 0.1 mm thin part: no anchor
// tie), ec_turbine-A similarity (a curve read open in the cover, periodic in the moved copy),
// bug24595 similarity (the moved copy holds one curve per edge where the cover shared one),
// trj6 round8 and similarity (twin nets 1e-8 of the size apart, paired by reading their slots).
class VerifyAttackedCorpus : public VerifyAttacked, public ::testing::WithParamInterface<std::pair<const char*, const char*>> {};

TEST_P(VerifyAttackedCorpus, KeepsEveryFaceAndFindsTheModifiedOne) {
  const auto [name, id] = GetParam();
  const fs::path file = corpus_dir() / name;
  if (!fs::exists(file)) GTEST_SKIP() << "corpus file absent: " << file;
  ASSERT_TRUE(mark(file));
  expect_attack_keeps_everything(id);
  expect_modified_face_found(id);
}

INSTANTIATE_TEST_SUITE_P(Files, VerifyAttackedCorpus,
                         ::testing::Values(std::pair{"occt__bug24595_281390.stp", "round8"},
                                           std::pair{"occt__bug24595_281390.stp", "similarity"},
                                           std::pair{"m5stack__Stamp_C6LoRa_SMD.step", "round8"},
                                           std::pair{"occt__ec_turbine-A.stp", "similarity"},
                                           std::pair{"occt__trj6_k1-td-214.stp", "round8"},
                                           std::pair{"occt__trj6_k1-td-214.stp", "similarity"}),
                         [](const auto& param) {
                           std::string name = std::string(param.param.first) + "_" + param.param.second;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

TEST_F(VerifyAttacked, SampleOlderRecordFormatsStillVerify) {
  ASSERT_TRUE(mark(sample_model()));
  expect_older_formats_verify();
}

}  // namespace
}  // namespace knotmark::testing
