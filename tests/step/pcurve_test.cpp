// The pcurves of a marked file as written (not as OCCT heals them): wherever the original's pcurve
// shares its edge curve's parameter, the marked file's does too, so that OCCT's reader keeps the
// mark's exact pcurves instead of projecting its own. The generated sample's pcurves are all LINEs
// on B-spline surfaces whose edge curves are slots too: before the fix every one of them was
// dropped and re-projected on reading (2.7× the original's read time on two copies of the 48x12 loft).
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "exactness.h"
#include "knotmark/knotmark.h"
#include "same_parameter.h"
#include "sample_suite.h"

namespace knotmark {
namespace {

namespace fs = std::filesystem;

class Pcurves : public test::SampleSuite<Pcurves> {
 public:
  static constexpr const char* prefix = "knotmark-pcurves-";
};

TEST_F(Pcurves, MarkedLinePcurvesStillShareTheirEdgeCurvesParameter) {
  const std::uint64_t seed = std::random_device{}();
  SCOPED_TRACE("key seed " + std::to_string(seed));
  const std::string message = "same parameter";
  const std::vector<std::uint8_t> payload(message.begin(), message.end());
  MarkOptions options;
  options.accept_low_redundancy = true;
  const fs::path out = path("marked.step");
  auto summary = embed_file(sample(), out, payload, test::seeded_key(seed), options);
  ASSERT_TRUE(summary) << summary.error().message;
  ASSERT_EQ(summary->slots_unmarked, 0u);
  test::expect_exact(sample(), out);

  auto cover = step::read_step(sample());
  ASSERT_TRUE(cover);
  const double size = test::box_diagonal(cover->shape);
  ASSERT_GT(size, 0);
  const auto before = test::pcurve_deviations(sample(), size), after = test::pcurve_deviations(out, size);
  // 12 sides, each a B-spline surface with 4 edges: 48 pcurves, every one a LINE sharing its
  // edge curve's parameter in the original.
  ASSERT_EQ(before.size(), 48u);
  double worst_before = 0, worst_after = 0;
  for (const auto& [id, d] : before) {
    worst_before = std::max(worst_before, d);
    ASSERT_TRUE(after.count(id)) << "pcurve #" << id << " is gone";
    worst_after = std::max(worst_after, after.at(id));
    EXPECT_LE(after.at(id), 1e-12) << "pcurve #" << id << " no longer follows its edge curve";
  }
  EXPECT_LE(worst_before, 1e-12);
  std::cout << "key seed " << seed << ": " << before.size() << " pcurves, |S(p(t)) - C(t)| / size at most "
            << worst_before << " before, " << worst_after << " after marking\n";
}

}  // namespace
}  // namespace knotmark
