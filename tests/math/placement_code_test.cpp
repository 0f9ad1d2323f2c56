// Offset coding of placement moves: every symbol comes back, survives rounding of every real to
// 6 significant digits at model sizes 1e-3 .. 1e4, and a reset or re-framed suspect is an erasure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "analytic_carriers.h"
#include "knotmark/placement.h"

namespace knotmark {
namespace {

using testing::Rng;
using testing::test_seed;
using testing::uniform;

std::vector<std::uint32_t> random_symbols(Rng& rng, CarrierKind kind, int bits) {
  std::vector<std::uint32_t> s;
  for (std::size_t i = 0; i < freedoms(kind).size(); ++i)
    s.push_back(static_cast<std::uint32_t>(testing::uniform_int(rng, 0, (1 << bits) - 1)));
  return s;
}

TEST(PlacementCode, EverySymbolOfEveryFreedomComesBack) {
  Rng rng(test_seed(4301));
  for (const int bits : {1, 4, 8, 12, 16}) {
    for (const CarrierKind kind : testing::all_kinds) {
      const std::size_t n = freedoms(kind).size();
      const std::uint32_t count = bits <= 12 ? (1u << bits) : 3000u;
      for (std::uint32_t k = 0; k < count; ++k) {
        // Given a symbol on every freedom of a random carrier
        const double size = std::pow(10.0, -3 + static_cast<int>(k % 8));
        const Carrier cover = testing::random_carrier(rng, kind, size);
        std::vector<std::uint32_t> symbols(n, bits <= 12 ? k : static_cast<std::uint32_t>(rng() % (1u << bits)));
        if (n > 1) symbols[1] = (symbols[0] * 7 + 3) % (1u << bits);
        // When the placement is moved by them and read back from the moved carrier
        const auto move = placement_move(cover, symbols, bits, size);
        ASSERT_TRUE(move) << move.error().message;
        const auto reads = read_symbols(cover, *apply(cover, *move), bits, size);
        // Then each slot reads its symbol
        ASSERT_EQ(reads.size(), n);
        for (std::size_t i = 0; i < n; ++i) {
          ASSERT_TRUE(reads[i]) << reads[i].error().message << " kind " << int(kind) << " bits " << bits;
          ASSERT_EQ(*reads[i], symbols[i]) << "kind " << int(kind) << " bits " << bits << " slot " << i;
        }
      }
    }
  }
}

/// Worst offset errors of suspects rounded to some number of digits: angle in turns, slide × size.
struct RoundingErrors {
  double angle = 0.0, slide = 0.0, residual = 0.0;
  int refused = 0;  // suspects whose frames are no longer orthonormal within the tolerances
  void add(const PlacementMove& truth, const Result<MoveFit>& read, CarrierKind kind, double size) {
    if (!read) {
      ++refused;
      return;
    }
    const MoveFit& fit = *read;
    residual = std::max(residual, fit.residual);
    if (kind != CarrierKind::line)
      angle = std::max(angle, std::abs(std::remainder(fit.move.angle - truth.angle, two_pi)) / two_pi);
    slide = std::max({slide, std::abs(fit.move.along_axis - truth.along_axis) / size,
                      std::abs(fit.move.in_plane[0] - truth.in_plane[0]) / size,
                      std::abs(fit.move.in_plane[1] - truth.in_plane[1]) / size});
  }
  void print(int digits) const {
    std::cout << "[ measured ] " << digits << " digits: worst angle error " << angle * two_pi << " rad, slide error "
              << slide << " x size, residual " << residual << ", " << refused << " refused; margin (half bin / error) at L = 8, 12, 14, 16:";
    for (const int bits : {8, 12, 14, 16})
      std::cout << " angle " << angle_code(bits).bin_width() / 2 / angle << " slide "
                << slide_code(bits).bin_width() / 2 / slide << (bits < 16 ? ";" : "\n");
  }
};

TEST(PlacementCode, SymbolsSurviveRoundingEveryRealToSixDigits) {
  // Given random carriers of every kind in models of size 1e-3 .. 1e4 marked with L-bit symbols
  Rng rng(test_seed(4302));
  RoundingErrors six, five, four;
  int reads = 0;
  for (int trial = 0; trial < 16000; ++trial) {
    const int bits = trial % 2 == 0 ? 8 : max_six_digit_slide_bits;
    const CarrierKind kind = testing::all_kinds[trial % 7];
    const double size = std::pow(10.0, -3 + (trial / 7) % 8);
    const Carrier cover = testing::random_carrier(rng, kind, size);
    const std::vector<std::uint32_t> symbols = random_symbols(rng, kind, bits);
    const PlacementMove move = *placement_move(cover, symbols, bits, size);
    const Carrier stego = *apply(cover, move);
    // When every real of the stego placement and shape is rounded to 6 significant digits
    const Carrier suspect = testing::rounded(stego, 6);
    const auto fit = fit_move(cover, suspect, size);
    ASSERT_TRUE(fit) << fit.error().message;
    six.add(move, fit, kind, size);
    // Then every slot still reads its symbol, at L = 8 (the codec's default) and at L = 12
    const auto read = read_symbols(cover, suspect, bits, size);
    for (std::size_t i = 0; i < read.size(); ++i, ++reads) {
      ASSERT_TRUE(read[i]) << read[i].error().message << " kind " << int(kind) << " size " << size;
      ASSERT_EQ(*read[i], symbols[i]) << "kind " << int(kind) << " size " << size << " bits " << bits;
    }
    // (5 and 4 digits are only measured)
    five.add(move, fit_move(cover, testing::rounded(stego, 5), size), kind, size);
    four.add(move, fit_move(cover, testing::rounded(stego, 4), size), kind, size);
  }
  // and the margin, half a bin over the worst offset error, is stated
  std::cout << "[ measured ] " << reads << " reads at 6 digits, all correct\n";
  six.print(6);
  five.print(5);
  four.print(4);
  EXPECT_LT(six.residual, placement_fit_tolerance / 10);
  EXPECT_GT(angle_code(8).bin_width() / 2 / six.angle, 100.0);
  EXPECT_GT(angle_code(16).bin_width() / 2 / six.angle, 10.0);
  EXPECT_GT(slide_code(8).bin_width() / 2 / six.slide, 10.0);
  EXPECT_GT(slide_code(max_six_digit_slide_bits).bin_width() / 2 / six.slide, 4.0);
}

TEST(PlacementCode, TheCoversOwnFrameReadsAsAnErasure) {
  // Given an unmarked (or reset) suspect: the cover's own placement
  Rng rng(test_seed(4303));
  for (const CarrierKind kind : testing::all_kinds) {
    const Carrier cover = testing::random_carrier(rng, kind, 10.0);
    // Then no slot reads a symbol
    for (const auto& r : read_symbols(cover, cover, 8, 10.0)) {
      ASSERT_FALSE(r) << "kind " << int(kind);
      EXPECT_EQ(r.error().code, Errc::offset_out_of_range);
    }
  }
  // and a frame reset to the cover's ref on a marked plane erases the angle slot only
  Carrier plane = testing::random_carrier(rng, CarrierKind::plane, 10.0);
  const std::vector<std::uint32_t> symbols{17, 200, 3};
  Carrier stego = *apply(plane, *placement_move(plane, symbols, 8, 10.0));
  stego.frame.ref = plane.frame.ref;
  const auto reads = read_symbols(plane, stego, 8, 10.0);
  EXPECT_FALSE(reads[0]);
  EXPECT_EQ(*reads[1], 200u);
  EXPECT_EQ(*reads[2], 3u);
}

TEST(PlacementCode, AReFramedSuspectReadsAsAnErasureNeverASymbol) {
  Rng rng(test_seed(4304));
  const double size = 100.0;
  for (const CarrierKind kind : testing::all_kinds) {
    const Carrier cover = testing::random_carrier(rng, kind, size);
    const std::vector<std::uint32_t> symbols = random_symbols(rng, kind, 8);
    const Carrier stego = *apply(cover, *placement_move(cover, symbols, 8, size));
    // Given re-framed suspects: the axis reversed, the axis tilted by 1e-2, the location off the
    // axis (or off the plane, or a moved centre) by 1e-2 of the size
    Carrier reversed = stego, tilted = stego, shifted = stego;
    reversed.frame.axis = testing::scale(-1.0, stego.frame.axis);
    const Vec3 y = stego.frame.y();
    tilted.frame.axis = testing::add(stego.frame.axis, testing::scale(1e-2, stego.frame.ref));
    tilted.frame.ref = testing::add(stego.frame.ref, testing::scale(-1e-2, stego.frame.axis));
    const Vec3 off = kind == CarrierKind::plane ? stego.frame.axis : (kind == CarrierKind::line ? testing::random_unit(rng) : y);
    shifted.frame.location = testing::add(stego.frame.location, testing::scale(1e-2 * size, off));
    if (kind == CarrierKind::line) {  // a component along the line would be a slide
      const Vec3 d = testing::add(shifted.frame.location, testing::scale(-1.0, stego.frame.location));
      const Vec3 along = testing::scale(testing::dot3(d, stego.frame.axis), stego.frame.axis);
      const Vec3 across = testing::add(d, testing::scale(-1.0, along));
      const double n = std::hypot(across[0], across[1], across[2]);
      shifted.frame.location = testing::add(stego.frame.location, testing::scale(1e-2 * size / n, across));
    }
    // Then every slot is an erasure
    for (const Carrier& suspect : {reversed, tilted, shifted})
      for (const auto& r : read_symbols(cover, suspect, 8, size)) {
        ASSERT_FALSE(r) << "kind " << int(kind);
        EXPECT_EQ(r.error().code, Errc::not_placement_move);
      }
  }
}

TEST(PlacementCode, BadRequestsAreRefused) {
  Carrier c;
  c.kind = CarrierKind::cylinder;
  c.radius = 1.0;
  const std::vector<std::uint32_t> one{1}, two{1, 2}, big{1, 256};
  EXPECT_EQ(placement_move(c, one, 8, 1.0).error().code, Errc::invalid_argument);
  EXPECT_EQ(placement_move(c, big, 8, 1.0).error().code, Errc::invalid_argument);
  EXPECT_EQ(placement_move(c, two, 0, 1.0).error().code, Errc::invalid_argument);
  EXPECT_EQ(placement_move(c, two, 8, 0.0).error().code, Errc::invalid_argument);
  EXPECT_TRUE(placement_move(c, two, 8, 1.0));
  Carrier other = c;
  other.kind = CarrierKind::sphere;
  EXPECT_EQ(fit_move(c, other, 1.0).error().code, Errc::invalid_argument);
  other = c;
  other.radius = -1.0;
  EXPECT_EQ(fit_move(c, other, 1.0).error().code, Errc::ambiguous_frame);
  for (const auto& r : read_symbols(c, other, 8, 1.0)) EXPECT_EQ(r.error().code, Errc::ambiguous_frame);
  EXPECT_EQ(freedoms(CarrierKind::plane).size(), 3u);
  EXPECT_EQ(freedoms(CarrierKind::line), std::vector<Freedom>{Freedom::along_axis});
}

}  // namespace
}  // namespace knotmark
