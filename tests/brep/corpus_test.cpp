// Given every corpus file that OCCT reads, When it is marked with seeded random symbols, Then the
// same figures hold as for the fixtures. One test per corpus file (BrepCorpus/File.Marks/<index>),
// so `ctest -R brep -j2` runs files in parallel and a failure names its file. Each test prints its
// row of the docs/brep.md corpus table; set KNOTMARK_BREP_TABLE=<path> to append the row to a file
// (one write per row, O_APPEND: safe from parallel test processes).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "brep_cycle.h"
#include "knotmark/brep.h"
#include "support/step_io.h"

namespace knotmark::test {
namespace {

/// Seeds are seed_base + 1 + the file's index in the sorted listing of the corpus folder.
constexpr std::uint32_t seed_base = 2000;
/// Relative area and volume drift accepted after a mark (MarkCheck::passed).
constexpr double property_drift_bound = 1e-10;

struct CorpusFile {
  std::filesystem::path path;  ///< empty: no corpus (the single test skips)
  std::size_t index = 0;
};

/// The file name, which gtest prints beside each test's index in the listing: gtest_discover_tests
/// then names the CTest entry brep.BrepCorpus/File.Marks/<file name> (its "pretty values").
void PrintTo(const CorpusFile& f, std::ostream* os) {
  *os << (f.path.empty() ? std::string("no_corpus") : f.path.filename().string());
}

/// Read at test discovery time (gtest_discover_tests runs the binary to list the tests).
std::vector<CorpusFile> corpus_files() {
  const std::filesystem::path dir = KNOTMARK_CORPUS_DIR;
  std::vector<std::filesystem::path> paths;
  std::error_code ec;
  if (std::filesystem::is_directory(dir, ec))
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (e.is_regular_file()) paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  std::vector<CorpusFile> out;
  for (std::size_t i = 0; i < paths.size(); ++i) out.push_back({paths[i], i});
  if (out.empty()) out.push_back({});
  return out;
}

std::map<std::string, std::string> exporters(const std::filesystem::path& catalog) {
  std::map<std::string, std::string> out;
  std::ifstream in(catalog);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, '\t')) cols.push_back(c);
    if (cols.size() > 7) out[cols[0]] = cols[7];
  }
  return out;
}

std::string sci(double x) {
  std::ostringstream os;
  os << std::setprecision(2) << std::scientific << x;
  return os.str();
}

void emit_row(const std::string& row) {
  std::cout << "[table] " << row;
  if (const char* out = std::getenv("KNOTMARK_BREP_TABLE")) std::ofstream(out, std::ios::app) << row << std::flush;
}

class File : public testing::TestWithParam<CorpusFile> {};

TEST_P(File, Marks) {
  const CorpusFile& cf = GetParam();
  if (cf.path.empty()) GTEST_SKIP() << "no corpus at " << KNOTMARK_CORPUS_DIR;
  test_support::silence_occt();
  const std::string file = cf.path.filename().string();
  const std::string exporter = exporters(cf.path.parent_path().parent_path() / "catalog.tsv")[file];
  SCOPED_TRACE(file);
  const TopoDS_Shape shape = test_support::read_step(cf.path.string());
  if (shape.IsNull()) {
    // Not a failure: the catalog lists files without geometry (koch__Follower_Arm).
    emit_row("| " + file + " | " + exporter + " | — | — | no shape | | | | | | |\n");
    GTEST_SKIP() << file << ": OCCT reads no shape";
  }
  auto sv = survey(shape);
  ASSERT_TRUE(sv) << sv.error().message;
  std::ostringstream row, skipped;
  for (SkipReason r : {SkipReason::not_bspline, SkipReason::periodic, SkipReason::closed, SkipReason::unclamped,
                       SkipReason::degenerate_edge, SkipReason::pcurve_not_exact, SkipReason::pcurve_degree_high,
                       SkipReason::edge_not_same_parameter, SkipReason::reference_near_end, SkipReason::duplicate_net,
                       SkipReason::crossing_wire})
    if (std::size_t n = sv->skipped_for(r)) skipped << to_string(r) << ": " << n << "; ";
  row << "| " << file << " | " << exporter << " | " << sv->surface_slots << " | " << sv->curve_slots << " | "
      << skipped.str() << " | ";
  if (sv->slots() == 0) {
    emit_row(row.str() + "capacity 0 | | | | | |\n");
    GTEST_SKIP() << file << ": capacity 0";
  }
  const CycleResult r = run_cycle(shape, "corpus", seed_base + 1 + std::uint32_t(cf.index), false);
  // Area and volume as the embed accepts them: within 1e-10, or within twice the
  // noise the integrator shows on the same faces (docs/pipeline.md). check_mark's adaptive
  // figure needs no noise on knot-line crossings (pcurves refined there,
  // occt__trj3_s1-id-203); four files still do, on faces where BRepGProp is off on both sides
  // without any crossing (docs/brep.md, "Area drift of a marked face").
  auto within = [](double drift, double noise) { return drift <= property_drift_bound || drift <= 2 * noise; };
  EXPECT_TRUE(within(r.check.area_drift_rel, r.check.area_noise_rel)) << "area drift: " << r.check.summary();
  EXPECT_TRUE(within(r.check.volume_drift_rel, r.check.volume_noise_rel)) << "volume drift: " << r.check.summary();
  const bool ok = r.check.geometry_passed() && r.reread_ok &&
                  r.erasures_memory + r.errors_memory + r.erasures_reread + r.errors_reread == 0;
  const double dev = std::max(r.check.max_eval_deviation_rel, r.check.max_projection_deviation_rel);
  row << sci(dev) << " | " << sci(r.check.max_boundary_deviation_rel) << " | " << sci(r.check.area_drift_rel) << " ("
      << sci(r.check.area_noise_rel) << ") | " << sci(r.check.volume_drift_rel) << " (" << sci(r.check.volume_noise_rel)
      << ") | " << std::fixed << std::setprecision(3) << r.mark_seconds << std::defaultfloat << " | "
      << (r.erasures_memory + r.errors_memory == 0 ? "all" : "FAIL") << " / "
      << (r.reread_ok && r.erasures_reread + r.errors_reread == 0 ? "all" : "FAIL") << (ok ? "" : " (FAILED)")
      << " |\n";
  emit_row(row.str());
}

INSTANTIATE_TEST_SUITE_P(BrepCorpus, File, testing::ValuesIn(corpus_files()));

}  // namespace
}  // namespace knotmark::test
