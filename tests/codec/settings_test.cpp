// MarkSettings: one value for the bits per slot, offset range, MAC size and minimum redundancy.
#include <gtest/gtest.h>

#include "knotmark/settings.h"

namespace knotmark {
namespace {

TEST(MarkSettings, DefaultsAreTheLayersDefaults) {
  const MarkSettings settings;
  EXPECT_TRUE(validate(settings));
  const OffsetCode code = settings.offset_code();
  const OffsetCode plain_code;
  EXPECT_EQ(code.bits, plain_code.bits);
  EXPECT_EQ(code.min_rel, plain_code.min_rel);
  EXPECT_EQ(code.max_rel, plain_code.max_rel);
  const CodecParams params = settings.codec_params();
  const CodecParams plain_params;
  EXPECT_EQ(params.symbol_bits, plain_params.symbol_bits);
  EXPECT_EQ(params.mac_bits, plain_params.mac_bits);
  EXPECT_EQ(params.min_redundancy, plain_params.min_redundancy);
  EXPECT_FALSE(params.accept_low_redundancy);
}

TEST(MarkSettings, OneBitsValueForOffsetsAndSymbols) {
  const MarkSettings settings{6, 0.002, 0.02, 96, 0.1};
  const OffsetCode code = settings.offset_code();
  const CodecParams params = settings.codec_params(true);
  EXPECT_EQ(code.bits, 6);
  EXPECT_EQ(params.symbol_bits, 6);
  EXPECT_EQ(code.min_rel, 0.002);
  EXPECT_EQ(code.max_rel, 0.02);
  EXPECT_EQ(params.mac_bits, 96);
  EXPECT_EQ(params.min_redundancy, 0.1);
  EXPECT_TRUE(params.accept_low_redundancy);
}

TEST(MarkSettings, ValidateRefusesWhatALayerRefuses) {
  auto refused = [](MarkSettings s) {
    auto ok = validate(s);
    return !ok && ok.error().code == Errc::invalid_argument;
  };
  EXPECT_TRUE(refused({.bits = 0}));
  EXPECT_TRUE(refused({.bits = 17}));
  EXPECT_TRUE(refused({.min_rel = 0.01, .max_rel = 0.001}));
  EXPECT_TRUE(refused({.bits = 16, .min_rel = 0.001, .max_rel = 0.001 + 1e-5}));  // bins below 1e-9
  EXPECT_TRUE(refused({.mac_bits = 20}));
  EXPECT_TRUE(refused({.mac_bits = 60}));
  EXPECT_TRUE(refused({.min_redundancy = 1.0}));
  EXPECT_TRUE(validate({.bits = 16, .mac_bits = 128, .min_redundancy = 0}));
}

TEST(MarkSettings, EqualityComparesEveryField) {
  const MarkSettings a;
  EXPECT_EQ(a, MarkSettings{});
  EXPECT_NE(a, MarkSettings{.bits = 7});
  EXPECT_NE(a, MarkSettings{.max_rel = 0.02});
  EXPECT_NE(a, MarkSettings{.mac_bits = 32});
  EXPECT_NE(a, MarkSettings{.min_redundancy = 0.3});
}

TEST(MarkSettings, TheMinimumRedundancyDoesNotChangeHowAMarkReads) {
  const MarkSettings a;
  EXPECT_TRUE(read_alike(a, MarkSettings{.min_redundancy = 0.5}));
  EXPECT_FALSE(read_alike(a, MarkSettings{.bits = 6}));
  EXPECT_FALSE(read_alike(a, MarkSettings{.min_rel = 0.002}));
  EXPECT_FALSE(read_alike(a, MarkSettings{.max_rel = 0.02}));
  EXPECT_FALSE(read_alike(a, MarkSettings{.mac_bits = 96}));
}

}  // namespace
}  // namespace knotmark
