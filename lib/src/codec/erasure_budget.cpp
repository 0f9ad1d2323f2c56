// The erasure budget of a mark with unmarked slots: what it still survives, and whether that is
// enough.
#include "codec/erasure_budget.h"

#include <algorithm>

namespace knotmark::codec {

Robustness less_erasures(Robustness r, std::size_t unmarked) {
  auto minus = [&](std::size_t x) { return x > unmarked ? x - unmarked : 0; };
  r.erasures_survived = minus(r.erasures_survived);
  r.random_erasures_survived = minus(r.random_erasures_survived);
  r.errors_survived = std::min(r.errors_survived, r.erasures_survived / 2);  // an error costs two erasures
  r.random_errors_survived = std::min(r.random_errors_survived, r.random_erasures_survived / 2);
  return r;
}

Result<ErasureBudget> erasure_budget(std::size_t unmarked, std::size_t slots, const Robustness& full,
                                     const CodecParams& params) {
  ErasureBudget out;
  out.guaranteed = full.erasures_survived;
  out.random_left = less_erasures(full, unmarked).random_erasures_survived;
  if (unmarked > full.erasures_survived) {
    out.verdict = ErasureVerdict::beyond_guarantee;
    return out;
  }
  auto capacity = knotmark::capacity(slots, params);
  if (!capacity) return Unexpected(capacity.error());
  out.required = capacity->erasures_required;
  if (out.random_left < out.required && !params.accept_low_redundancy) out.verdict = ErasureVerdict::low_redundancy;
  return out;
}

}  // namespace knotmark::codec
