#pragma once
// Keys for tests, drawn from a seed (tests print the seed, so that a failure can be re-run).

#include <array>
#include <cstdint>
#include <random>
#include <span>

#include "knotmark/key.h"

namespace knotmark::test_support {

/// The key of `seed`: the low bytes of mt19937_64 draws.
inline SecretKey seeded_key(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::array<std::uint8_t, SecretKey::size> bytes{};
  for (auto& b : bytes) b = std::uint8_t(rng() & 0xFFu);
  return SecretKey(std::span<const std::uint8_t, SecretKey::size>(bytes));
}

}  // namespace knotmark::test_support
