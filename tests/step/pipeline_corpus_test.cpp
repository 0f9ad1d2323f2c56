// Every corpus file through the file-level pipeline (issue 5): mark it; then (a) the output is a
// clean splice of the input (only rewritten and appended instances differ); (b) plain OCCT reads
// the output into the original's shape within the exactness bounds; (c) every pcurve that shares
// its edge curve's parameter in the input still does in the output; (d) extraction from
// (original file, marked file) returns the message with no erasure. A file without capacity must
// be refused with no output.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <iostream>
#include <random>
#include <filesystem>
#include <map>

#include <BRepGProp.hxx>
#include <BRep_Tool.hxx>
#include <GProp_GProps.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>

#include "knotmark/brep.h"
#include "knotmark/knotmark.h"
#include "step/occt_reader.h"
#include "step/part21.h"
#include "step/splice.h"
#include "same_parameter.h"
#include "support/temp_dir.h"

namespace knotmark {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> corpus_files() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(KNOTMARK_CORPUS_DIR, ec)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  if (names.empty()) names.push_back("none");  // one test that skips: no corpus beside the checkout
  return names;
}

/// The key of a file's run is seeded, so that a failure can be re-run: seed = base + 1 + the
/// file's index in the sorted listing; the base is 3000 or KNOTMARK_CORPUS_SEED_BASE (to try
/// other keys). The offsets, and so some figures, depend on the key.
std::uint32_t key_seed(const std::string& file) {
  const char* env = std::getenv("KNOTMARK_CORPUS_SEED_BASE");
  const std::uint32_t base = env ? std::uint32_t(std::strtoul(env, nullptr, 10)) : 3000;
  const auto files = corpus_files();
  return base + 1 + std::uint32_t(std::find(files.begin(), files.end(), file) - files.begin());
}

SecretKey seeded_key(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::array<std::uint8_t, SecretKey::size> bytes{};
  for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
  return SecretKey(bytes);
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

// What OCCT's reader itself leaves open in area and volume: where a file has no pcurves the reader
// projects each edge onto its (re)parameterized surface and approximates within the edge's
// tolerance, so the area it integrates can move by up to Σ length·tolerance over the edges (twice:
// both faces of an edge), and the volume by the area times the largest tolerance.
struct ReaderSlack {
  double area_rel = 0, volume_rel = 0;
};
ReaderSlack reader_slack(const TopoDS_Shape& shape) {
  GProp_GProps surface;
  BRepGProp::SurfaceProperties(shape, surface);
  double length_tolerance = 0, max_tolerance = 0;
  TopTools_IndexedMapOfShape edges;
  TopExp::MapShapes(shape, TopAbs_EDGE, edges);
  for (int i = 1; i <= edges.Extent(); ++i) {
    const TopoDS_Edge& e = TopoDS::Edge(edges(i));
    GProp_GProps line;
    BRepGProp::LinearProperties(e, line);
    length_tolerance += 2 * line.Mass() * BRep_Tool::Tolerance(e);
    max_tolerance = std::max(max_tolerance, BRep_Tool::Tolerance(e));
  }
  GProp_GProps solid;
  BRepGProp::VolumeProperties(shape, solid);
  const double area = surface.Mass(), volume = std::abs(solid.Mass());
  return {area > 0 ? length_tolerance / area : 0, volume > 0 ? area * max_tolerance / volume : 0};
}

/// A pcurve shares its edge curve's parameter when |S(p(t)) − C(t)| stays within this share of the
/// model size (OCCT's reader asks for its precision, 1e-7 mm and up, on models of 10–1000 mm).
constexpr double same_parameter_rel = 1e-7;

class PipelineCorpus : public ::testing::TestWithParam<std::string> {
 protected:
  test_support::TempDir temp_{"knotmark-pipeline-"};
  const fs::path dir_ = temp_.path();
};

TEST_P(PipelineCorpus, MarkSpliceRereadExtract) {
  const fs::path in = fs::path(KNOTMARK_CORPUS_DIR) / GetParam();
  if (!fs::exists(in)) GTEST_SKIP() << "no corpus at " << KNOTMARK_CORPUS_DIR;
  const fs::path out = dir_ / "marked.step";
  const std::uint32_t seed = key_seed(GetParam());
  std::cout << "[seed] " << seed << '\n';
  SCOPED_TRACE("key seed " + std::to_string(seed));
  const SecretKey key = seeded_key(seed);
  MarkOptions options;
  options.accept_low_redundancy = true;

  auto info = inspect_file(in, options);
  if (!info) {
    // Only a file without geometry may be unreadable as a model.
    EXPECT_EQ(info.error().code, Errc::no_shape) << info.error().message;
    EXPECT_FALSE(embed_file(in, out, std::vector<std::uint8_t>{1}, key, options));
    EXPECT_FALSE(fs::exists(out));
    return;
  }
  const std::size_t room = info->capacity.max_payload_any;
  if (room == 0) {
    auto refused = embed_file(in, out, std::vector<std::uint8_t>{1}, key, options);
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, Errc::no_capacity);
    EXPECT_FALSE(fs::exists(out));
    return;
  }
  std::vector<std::uint8_t> payload(std::min<std::size_t>(room, 16));
  for (std::size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<std::uint8_t>(0x41 + i * 7);

  // Every check adds to `problems`; the test fails on each of them.
  std::vector<std::string> problems;
  auto require = [&](bool ok, const std::string& what) {
    if (!ok) problems.push_back(what);
    return ok;
  };
  [&] {
    auto summary = embed_file(in, out, payload, key, options);
    if (!summary) {
      // Refusing is safe only when nothing was published.
      require(summary.error().code == Errc::internal && !fs::exists(out),
              "a refusal left output or was not a self-check refusal");
      require(false, "embed refused: " + summary.error().message);
      return;
    }
    require(summary->check.passed, "in-memory check: " + summary->check.summary);
    for (const std::string& why : summary->unmarked_reasons) std::cout << "[unmarked] " << why << '\n';
    require(summary->instances_rewritten > 0, "no instance rewritten");

    // (a) a clean splice: check_splice names every changed and appended instance.
    auto original = step::scan_file(in);
    auto marked = step::scan_file(out);
    if (!require(original && marked, "the files do not scan")) return;
    auto diff = step::check_splice(*original, *marked);
    if (!require(bool(diff), "not a clean splice: " + (diff ? std::string() : diff.error().message))) return;
    require(diff->changed.size() == summary->instances_rewritten, "changed instances differ from the report");
    require(diff->appended.size() == summary->instances_appended, "appended instances differ from the report");

    // (b) plain OCCT reads the marked file into the original's shape.
    auto cover = step::read_step(in);
    auto stego = step::read_step(out);
    if (!require(cover && stego, "OCCT cannot read the files")) return;
    auto check = check_mark(cover->shape, stego->shape);
    if (!require(bool(check), "check_mark failed")) return;
    const MarkCheck& c = *check;
    const std::string figures = " (" + c.summary() + ")";
    require(!c.valid_before || c.valid_after, "re-read shape invalid" + figures);
    require(c.faces_before == c.faces_after && c.edges_before == c.edges_after, "topology counts differ" + figures);
    require(c.max_eval_deviation_rel <= 1e-12, "evaluation deviation" + figures);
    require(c.max_projection_deviation_rel <= 1e-12, "projection deviation" + figures);
    // Area and volume as OCCT's reader rebuilds them: within its integrator noise, or within the
    // slack its own pcurve approximation leaves (files without pcurves).
    const ReaderSlack slack = reader_slack(cover->shape);
    require(c.area_drift_rel <= std::max({1e-10, 2 * c.area_noise_rel, slack.area_rel}), "area drift" + figures);
    require(c.volume_drift_rel <= std::max({1e-10, 2 * c.volume_noise_rel, slack.volume_rel}), "volume drift" + figures);

    // (c) every pcurve that shares its edge curve's parameter in the original (as written; OCCT's
    // reader keeps only those) still does in the marked file.
    const double size = test::box_diagonal(cover->shape);
    const auto before = test::pcurve_deviations(in, size), after = test::pcurve_deviations(out, size);
    std::size_t shared = 0, lost = 0;
    for (const auto& [id, d] : before) {
      if (d > same_parameter_rel) continue;
      ++shared;
      const auto it = after.find(id);
      if (it == after.end() || it->second > 2 * d + 1e-12) {
        if (lost++ < 3) std::cout << "[pcurve] #" << id << ": " << d << " -> " << (it == after.end() ? -1 : it->second) << '\n';
      }
    }
    std::cout << "[pcurves] " << before.size() << " on B-spline surfaces, " << shared << " sharing their edge curve's parameter, "
              << lost << " of them lost it\n";
    require(lost == 0, std::to_string(lost) + " pcurves no longer share their edge curve's parameter");

    // (d) extraction from the files returns the message, every slot read.
    auto suspect = Suspect::read(out);
    auto cover_record = read_cover(in, options);
    if (!require(suspect && cover_record, "cannot read suspect or cover")) return;
    require(cover_record->fingerprint == summary->cover.fingerprint, "cover fingerprint differs from the embed's");
    auto extraction = extract(*suspect, *cover_record, key);
    if (!require(bool(extraction), "no mark extracted: " + (extraction ? std::string() : extraction.error().message))) return;
    require(extraction->decoded.payload == payload, "wrong payload");
    // Only the slots that the embed left unmarked (wet paper) read as erasures.
    require(extraction->decoded.erasures == summary->slots_unmarked && extraction->decoded.corrected == 0,
            std::to_string(extraction->decoded.erasures) + " erased (" + std::to_string(summary->slots_unmarked) +
                " left unmarked) and " + std::to_string(extraction->decoded.corrected) + " corrected slots");
  }();

  for (const std::string& p : problems) ADD_FAILURE() << p;
}

INSTANTIATE_TEST_SUITE_P(Corpus, PipelineCorpus, ::testing::ValuesIn(corpus_files()), test_name);

}  // namespace
}  // namespace knotmark
