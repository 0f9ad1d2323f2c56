#pragma once
// The one rule for seeded random tests: the environment variable KNOTMARK_SEED, when set and not
// empty, overrides the test's own seed; the caller prints the seed it uses, so a failure can be re-run.

#include <cstdint>
#include <cstdlib>

namespace knotmark::test_support {

/// KNOTMARK_SEED if set and not empty, else `fallback`.
inline std::uint64_t seed_or_environment(std::uint64_t fallback) {
  const char* env = std::getenv("KNOTMARK_SEED");
  return env != nullptr && *env != '\0' ? std::strtoull(env, nullptr, 10) : fallback;
}

}  // namespace knotmark::test_support
