#pragma once
// Shared helpers of the codec tests: a seeded generator (KNOTMARK_SEED overrides, the seed is
// printed), random keys, covers and payloads.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "knotmark/codec.h"
#include "knotmark/key.h"
#include "support/seed.h"

namespace knotmark::testing {

inline std::uint64_t test_seed() {
  static const std::uint64_t seed = [] {
    const std::uint64_t s = test_support::seed_or_environment(std::random_device{}());
    std::cout << "codec tests: seed " << s << " (set KNOTMARK_SEED=" << s << " to repeat)\n";
    return s;
  }();
  return seed;
}

/// A generator for one test, seeded from the run's seed and the test's name.
inline std::mt19937_64 test_rng() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = std::string(info->test_suite_name()) + "." + info->name();
  return std::mt19937_64(test_seed() ^ std::hash<std::string>{}(name));
}

#define KNOTMARK_SEED_TRACE() SCOPED_TRACE("KNOTMARK_SEED=" + std::to_string(::knotmark::testing::test_seed()))

inline SecretKey random_key(std::mt19937_64& rng) {
  std::array<std::uint8_t, SecretKey::size> bytes;
  for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
  return SecretKey(bytes);
}

inline CoverFingerprint random_cover(std::mt19937_64& rng) {
  CoverFingerprint cover;
  for (auto& b : cover) b = static_cast<std::uint8_t>(rng());
  return cover;
}

inline std::vector<std::uint8_t> random_payload(std::mt19937_64& rng, std::size_t size) {
  std::vector<std::uint8_t> payload(size);
  for (auto& b : payload) b = static_cast<std::uint8_t>(rng());
  return payload;
}

inline std::vector<std::optional<std::uint32_t>> as_read(const std::vector<std::uint32_t>& symbols) {
  return {symbols.begin(), symbols.end()};
}

inline CodecParams with_bits(int bits) {
  CodecParams params;
  params.symbol_bits = bits;
  return params;
}

}  // namespace knotmark::testing
