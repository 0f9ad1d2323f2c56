#pragma once
// The settings a mark is made with, in one value: stored in its cover record (and so in the
// registry), so that extraction reads them from there instead of having them repeated.

#include "knotmark/codec.h"
#include "knotmark/math.h"
#include "knotmark/result.h"

namespace knotmark {

/// Bits per slot, the B-spline offset range, the MAC size and the minimum redundancy. The
/// analytic carriers' angle and slide codes follow from `bits` (knotmark/placement.h:
/// angle_code, slide_code), so they have no field of their own.
struct MarkSettings {
  int bits = 8;            ///< L, bits per slot, 1..16: the offset code's and the codec's symbols
  double min_rel = 0.001;  ///< B-spline offset range, relative to the domain length
  double max_rel = 0.01;
  int mac_bits = 64;            ///< truncated MAC, 32..128 in steps of 8
  double min_redundancy = 0.25;  ///< share of slots whose loss a mark must survive, [0, 1)

  OffsetCode offset_code() const noexcept { return {bits, min_rel, max_rel}; }
  /// `accept_low_redundancy` is a choice of one embed, not a setting of the mark.
  CodecParams codec_params(bool accept_low_redundancy = false) const noexcept {
    return {bits, mac_bits, min_redundancy, accept_low_redundancy};
  }
  friend bool operator==(const MarkSettings&, const MarkSettings&) = default;
};

/// Same bits, offset range and MAC size: a mark made with one is read with the other (the minimum
/// redundancy only decides whether an embed goes ahead).
inline bool read_alike(const MarkSettings& a, const MarkSettings& b) noexcept {
  return a.bits == b.bits && a.min_rel == b.min_rel && a.max_rel == b.max_rel && a.mac_bits == b.mac_bits;
}

/// Errors: invalid_argument (bits outside 1..16, an offset range the offset code refuses, a MAC
/// size or minimum redundancy the codec refuses), naming what is wrong.
Result<void> validate(const MarkSettings& settings);

}  // namespace knotmark
