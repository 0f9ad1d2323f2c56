// knotmark verify, face by face, through the built program: a marked copy keeps every face
// (exit 0), a moved plane is a modified face and a deleted face a missing one (exit 5), with the
// registry as with the original; a registry record without face prints says so and still
// verifies by primitives.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

#include "knotmark/knotmark.h"
#include "knotmark/registry.h"
#include "marked_cover.h"
#include "run.h"
#include "step/face_edits.h"

namespace knotmark::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

class VerifyFaces : public MarkedCover {
 protected:
  void SetUp() override {
    ASSERT_TRUE(mark_cover(sample_model(), "faces", {"--recipient", "Supplier F"}));
    // A cap: the only face on its PLANE entity.
    for (std::size_t i = 0; i < cover_.record.faces->size(); ++i)
      if ((*cover_.record.faces)[i].kind == SurfaceKind::plane) {
        plane_ = i;
        break;
      }
    ASSERT_TRUE(plane_);
  }
  const FacePrint& plane() const { return (*cover_.record.faces)[*plane_]; }
  json verify_json(const fs::path& suspect, bool registry, int expected_code) {
    const Ran r = knotmark({"verify", suspect.string(), registry ? "--registry" : "--original",
                            registry ? db().string() : sample_model().string(), "--key", key_, "--json"});
    EXPECT_EQ(r.code, expected_code) << r.out << r.err;
    return json::parse(r.out);
  }

  std::optional<std::size_t> plane_;
};

TEST_F(VerifyFaces, AMarkedCopyKeepsEveryFace) {
  const std::size_t total = cover_.record.faces->size();
  for (bool registry : {true, false}) {
    SCOPED_TRACE(registry ? "--registry" : "--original");
    const json j = verify_json(marked(), registry, 0);
    EXPECT_EQ(j["verdict"], "marked_identical");
    const json& f = j["faces"];
    ASSERT_TRUE(f["available"].get<bool>()) << j.dump();
    EXPECT_EQ(f["identical"].get<std::size_t>() + f["reparameterized"].get<std::size_t>(), total);
    EXPECT_GT(f["reparameterized"].get<int>(), 0);
    EXPECT_EQ(f["modified"].get<int>(), 0);
    EXPECT_EQ(f["missing"].get<int>(), 0);
    EXPECT_EQ(f["added"].get<int>(), 0);
    // Only the reparameterized faces are listed, each with its cover index and kind.
    EXPECT_EQ(f["non_identical"].size(), f["reparameterized"].get<std::size_t>());
    for (const json& e : f["non_identical"]) {
      EXPECT_EQ(e["verdict"], "reparameterized");
      EXPECT_EQ(e["kind"], "bspline");
      EXPECT_LT(e["face"].get<std::size_t>(), total);
    }
  }
  const Ran human = knotmark({"verify", marked().string(), "--registry", db().string(), "--key", key_});
  EXPECT_EQ(human.code, 0);
  EXPECT_NE(human.out.find("0 modified, 0 missing, 0 added"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("faces: "), std::string::npos) << human.out;
}

TEST_F(VerifyFaces, AMovedPlaneIsAModifiedFace) {
  const fs::path moved = dir_ / "moved.step";
  const auto& s = plane().surface;
  const double len = std::hypot(double(s[0]), double(s[1]), double(s[2]));
  write_text(moved, knotmark::test::move_plane(read_text(marked()), plane().entity,
                                               {double(s[0]) / len, double(s[1]) / len, double(s[2]) / len}, 1e-3 * cover_.record.model_size));
  for (bool registry : {true, false}) {
    SCOPED_TRACE(registry ? "--registry" : "--original");
    const json j = verify_json(moved, registry, 5);
    EXPECT_EQ(j["verdict"], "marked_modified");
    EXPECT_TRUE(j["valid_mark"].get<bool>());
    const json& f = j["faces"];
    EXPECT_EQ(f["modified"].get<int>(), 1);
    EXPECT_EQ(f["missing"].get<int>(), 0);
    EXPECT_EQ(f["added"].get<int>(), 0);
    const auto entry = std::find_if(f["non_identical"].begin(), f["non_identical"].end(),
                                    [](const json& e) { return e["verdict"] == "modified"; });
    ASSERT_NE(entry, f["non_identical"].end()) << f.dump();
    EXPECT_EQ((*entry)["face"].get<std::size_t>(), *plane_);
    EXPECT_EQ((*entry)["kind"], "plane");
    EXPECT_EQ((*entry)["cover_entity"].get<std::uint64_t>(), plane().entity);
  }
  const Ran human = knotmark({"verify", moved.string(), "--original", sample_model().string(), "--key", key_});
  EXPECT_EQ(human.code, 5);
  EXPECT_NE(human.out.find("1 modified"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("modified: cover face " + std::to_string(*plane_) + " (plane"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("DIFFERS"), std::string::npos) << human.out;
}

TEST_F(VerifyFaces, ADeletedFaceIsMissing) {
  const fs::path deleted = dir_ / "deleted.step";
  write_text(deleted, knotmark::test::delete_face_on(read_text(marked()), plane().entity));
  const json j = verify_json(deleted, true, 5);
  const json& f = j["faces"];
  EXPECT_EQ(f["missing"].get<int>(), 1);
  EXPECT_EQ(f["modified"].get<int>(), 0);
  EXPECT_EQ(f["added"].get<int>(), 0);
  const auto entry = std::find_if(f["non_identical"].begin(), f["non_identical"].end(),
                                  [](const json& e) { return e["verdict"] == "missing"; });
  ASSERT_NE(entry, f["non_identical"].end()) << f.dump();
  EXPECT_EQ((*entry)["face"].get<std::size_t>(), *plane_);
  EXPECT_TRUE((*entry)["suspect_face"].is_null());
}

TEST_F(VerifyFaces, ARecordWithoutFacePrintsSaysSo) {
  // A registry whose cover record was stored without face prints (as format 1 wrote it).
  const fs::path old_db = dir_ / "old.db";
  {
    auto registry = Registry::open(old_db);
    ASSERT_TRUE(registry);
    CoverRecord record = cover_.record;
    record.faces.reset();
    ASSERT_TRUE(registry->add_cover(cover_.fingerprint, cover_.source_name, cover_.source_hash, record));
  }
  const Ran r = knotmark({"verify", marked().string(), "--registry", old_db.string(), "--key", key_, "--json"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  const json j = json::parse(r.out);
  EXPECT_FALSE(j["faces"]["available"].get<bool>());
  EXPECT_EQ(j["verdict"], "marked_identical");
  const Ran human = knotmark({"verify", marked().string(), "--registry", old_db.string(), "--key", key_});
  EXPECT_NE(human.out.find("per-face verdicts unavailable"), std::string::npos) << human.out;

  // Registering the cover again (an embed with the same registry) adds its face prints.
  const Ran embed = knotmark({"embed", sample_model().string(), "-o", (dir_ / "again.step").string(), "--key", key_,
                              "--message", "faces", "--registry", old_db.string()});
  ASSERT_EQ(embed.code, 0) << embed.err;
  const Ran upgraded = knotmark({"verify", marked().string(), "--registry", old_db.string(), "--key", key_, "--json"});
  EXPECT_EQ(upgraded.code, 0) << upgraded.out << upgraded.err;
  EXPECT_TRUE(json::parse(upgraded.out)["faces"]["available"].get<bool>());
}

}  // namespace
}  // namespace knotmark::testing
