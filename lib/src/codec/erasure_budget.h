#pragma once
// How many slots a mark may leave without a symbol: the decoder reads them as erasures, so they
// come out of what the code can lose (docs/codec.md).

#include <cstddef>

#include "knotmark/codec.h"
#include "knotmark/result.h"

namespace knotmark::codec {

/// What a mark with `unmarked` slots already erased still survives: those slots count as lost.
/// (Aimed erasures: each lost slot takes one from the guaranteed figures; the random figures are
/// lowered by the same count, a slight overstatement when the unmarked slots share a block.)
Robustness less_erasures(Robustness r, std::size_t unmarked);

/// The budget's answer: `unmarked` slots are allowed, beyond the guaranteed erasures (always
/// refused), or leave fewer random erasures than min_redundancy requires (refused unless
/// accept_low_redundancy).
enum class ErasureVerdict { allowed, beyond_guarantee, low_redundancy };

struct ErasureBudget {
  ErasureVerdict verdict = ErasureVerdict::allowed;
  std::size_t guaranteed = 0;   ///< erasures the code survives at full robustness, aimed or not
  std::size_t random_left = 0;  ///< random erasures still survived with the unmarked slots lost
  std::size_t required = 0;     ///< erasures_required of min_redundancy (0 when beyond_guarantee)
};

/// Whether a mark of robustness `full` on `slots` slots may leave `unmarked` of them without a
/// symbol. Errors: invalid_argument (params, more than max_slots), as capacity.
Result<ErasureBudget> erasure_budget(std::size_t unmarked, std::size_t slots, const Robustness& full,
                                     const CodecParams& params);

}  // namespace knotmark::codec
