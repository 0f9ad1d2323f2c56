// The erasure budget of a mark with unmarked slots: what it still survives, and when the codec
// refuses it (beyond the guaranteed erasures always, below min_redundancy unless accepted).

#include <gtest/gtest.h>

#include "codec/erasure_budget.h"
#include "knotmark/codec.h"

namespace knotmark {
namespace {

TEST(ErasureBudget, LessErasuresTakesTheUnmarkedSlotsFromEveryFigure) {
  // Given a robustness of 40 erasures (aimed) and 60 (random), 20 and 30 errors
  const Robustness full{40, 20, 60, 30};
  // When 10 slots are left unmarked
  const Robustness left = codec::less_erasures(full, 10);
  // Then each erasure figure loses 10, and an error still costs two erasures
  EXPECT_EQ(left.erasures_survived, 30u);
  EXPECT_EQ(left.random_erasures_survived, 50u);
  EXPECT_EQ(left.errors_survived, 15u);
  EXPECT_EQ(left.random_errors_survived, 25u);
  // And more unmarked slots than a figure leave it at zero
  const Robustness none = codec::less_erasures(full, 100);
  EXPECT_EQ(none.erasures_survived, 0u);
  EXPECT_EQ(none.random_erasures_survived, 0u);
  EXPECT_EQ(none.errors_survived, 0u);
}

TEST(ErasureBudget, VerdictsFollowTheGuaranteeAndMinRedundancy) {
  // Given the robustness of a short message on 200 slots of 8 bits (one Reed–Solomon block)
  const std::size_t slots = 200;
  CodecParams params;
  auto full = robustness(slots, 8, params);
  ASSERT_TRUE(full) << full.error().message;
  auto capacity = knotmark::capacity(slots, params);
  ASSERT_TRUE(capacity) << capacity.error().message;
  const std::size_t required = capacity->erasures_required;
  ASSERT_GT(full->random_erasures_survived, required);

  // When no slot is unmarked, Then the mark is allowed
  auto none = codec::erasure_budget(0, slots, *full, params);
  ASSERT_TRUE(none);
  EXPECT_EQ(none->verdict, codec::ErasureVerdict::allowed);
  EXPECT_EQ(none->random_left, full->random_erasures_survived);
  EXPECT_EQ(none->required, required);

  // When exactly the margin above min_redundancy is unmarked, Then it is still allowed
  const std::size_t margin = full->random_erasures_survived - required;
  auto at_margin = codec::erasure_budget(margin, slots, *full, params);
  ASSERT_TRUE(at_margin);
  EXPECT_EQ(at_margin->verdict, codec::ErasureVerdict::allowed);
  EXPECT_EQ(at_margin->random_left, required);

  // When one more is unmarked (one block: the aimed and random figures are equal), Then low
  // redundancy is refused, unless accepted
  ASSERT_LE(margin + 1, full->erasures_survived);
  auto below = codec::erasure_budget(margin + 1, slots, *full, params);
  ASSERT_TRUE(below);
  EXPECT_EQ(below->verdict, codec::ErasureVerdict::low_redundancy);
  EXPECT_EQ(below->random_left, required - 1);
  CodecParams accepting = params;
  accepting.accept_low_redundancy = true;
  auto accepted = codec::erasure_budget(margin + 1, slots, *full, accepting);
  ASSERT_TRUE(accepted);
  EXPECT_EQ(accepted->verdict, codec::ErasureVerdict::allowed);

  // When more than the guaranteed erasures are unmarked, Then it is refused even when accepted
  auto beyond = codec::erasure_budget(full->erasures_survived + 1, slots, *full, accepting);
  ASSERT_TRUE(beyond);
  EXPECT_EQ(beyond->verdict, codec::ErasureVerdict::beyond_guarantee);
  EXPECT_EQ(beyond->guaranteed, full->erasures_survived);
}

TEST(ErasureBudget, InvalidParamsAreAnError) {
  // Given params the codec refuses (no symbol bits), When the budget is asked, Then it fails
  CodecParams params;
  params.symbol_bits = 0;
  auto budget = codec::erasure_budget(0, 100, Robustness{10, 5, 10, 5}, params);
  ASSERT_FALSE(budget);
  EXPECT_EQ(budget.error().code, Errc::invalid_argument);
}

}  // namespace
}  // namespace knotmark
