// Frame, coding and slot placement of one mark. The construction, and why decoding may try every
// frame length without raising the false-accept probability above 2^-mac_bits: docs/codec.md.

#include "knotmark/codec.h"

#include <sodium.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>

#include "codec/bit_stream.h"
#include "codec/cover_keys.h"
#include "codec/permutation.h"
#include "codec/reed_solomon.h"
#include "codec/sodium_init.h"

namespace knotmark {
namespace {

using codec::BlockCode;
using codec::CoverKeys;
using codec::KeyStream;
using codec::Layout;

constexpr std::uint8_t frame_version = 1;
constexpr std::size_t header_bytes = 2;  // version, payload length
constexpr std::size_t mac_state_bytes = 16;  // BLAKE2b output before truncation (its minimum)
constexpr std::size_t nonce_bytes = 24;      // XChaCha20
/// min_redundancy · slots is rounded up to whole slots; the slack keeps 0.3 · 10 = 3.0000000000000004
/// from asking for 4.
constexpr double redundancy_slack = 1e-9;

static_assert(crypto_stream_xchacha20_NONCEBYTES == nonce_bytes);
static_assert(mac_state_bytes >= crypto_generichash_BYTES_MIN);

struct Checked {
  int bits;
  std::size_t mac_bytes;
};

Result<Checked> check_params(const CodecParams& params) {
  if (params.symbol_bits < 1 || params.symbol_bits > 16) {
    return fail(Errc::invalid_argument,
                "symbol_bits must be 1..16, not " + std::to_string(params.symbol_bits));
  }
  if (params.mac_bits < 32 || params.mac_bits > 128 || params.mac_bits % 8 != 0) {
    return fail(Errc::invalid_argument,
                "mac_bits must be 32..128 in steps of 8, not " + std::to_string(params.mac_bits));
  }
  if (!(params.min_redundancy >= 0.0 && params.min_redundancy < 1.0)) {
    return fail(Errc::invalid_argument, "min_redundancy must be in [0, 1)");
  }
  return Checked{params.symbol_bits, static_cast<std::size_t>(params.mac_bits / 8)};
}

Result<void> check_slots(std::size_t slots) {
  if (slots > max_slots) {
    return fail(Errc::invalid_argument,
                std::to_string(slots) + " slots: more than the codec's " + std::to_string(max_slots));
  }
  return {};
}

std::size_t codeword_bytes(std::size_t slots, int bits) { return slots * static_cast<std::size_t>(bits) / 8; }
std::size_t frame_size(std::size_t payload, std::size_t mac_bytes) { return header_bytes + payload + mac_bytes; }

std::size_t erasures_required(std::size_t slots, double min_redundancy) {
  return static_cast<std::size_t>(std::ceil(min_redundancy * static_cast<double>(slots) - redundancy_slack));
}

/// How damage to symbols becomes damage to blocks, for the robustness of any layout on these slots.
/// Guaranteed numbers: per block, the bytes the worst e symbols touch (symbols that share a byte
/// are counted as if they did not, which can only understate the robustness). Random numbers: the
/// keyed permutation makes the codeword positions of slots damaged without the key a uniformly
/// random set, so the damaged symbols that touch a block are hypergeometric; a union bound over
/// the blocks gives the failure probability.
class DamageTable {
 public:
  DamageTable(std::size_t slots, int bits) : slots_(slots) {
    const std::size_t bytes = codeword_bytes(slots, bits);
    const std::size_t blocks = codec::blocks_for(bytes);
    std::vector<std::vector<std::size_t>> touched(blocks);
    for (std::size_t k = 0; k < slots; ++k) {
      const codec::ByteSpan span = codec::bytes_of_symbol(k, bits);
      if (span.first >= bytes) continue;  // only padding bits
      std::array<std::size_t, 3> per_block{};  // L ≤ 16 touches at most 3 bytes
      std::array<std::size_t, 3> block_of{};
      std::size_t used = 0;
      for (std::size_t j = span.first; j <= std::min(span.last, bytes - 1); ++j) {
        const std::size_t b = j % blocks;
        std::size_t i = 0;
        while (i < used && block_of[i] != b) ++i;
        if (i == used) block_of[used++] = b;
        ++per_block[i];
      }
      for (std::size_t i = 0; i < used; ++i) touched[block_of[i]].push_back(per_block[i]);
    }
    worst_.resize(blocks);
    touching_.resize(blocks);
    widest_.resize(blocks);
    for (std::size_t b = 0; b < blocks; ++b) {
      std::sort(touched[b].begin(), touched[b].end(), std::greater<>());
      worst_[b].assign(1, 0);
      for (const std::size_t count : touched[b]) worst_[b].push_back(worst_[b].back() + count);
      touching_[b] = touched[b].size();
      widest_[b] = touched[b].empty() ? 1 : touched[b].front();
    }
    log_factorial_.resize(slots + 1, 0.0);
    for (std::size_t i = 1; i <= slots; ++i) log_factorial_[i] = log_factorial_[i - 1] + std::log(static_cast<double>(i));
  }

  Robustness robustness(const Layout& layout) const {
    Robustness r{slots_, slots_, 0, 0};
    for (std::size_t b = 0; b < layout.blocks; ++b) {
      if (layout.block_data(b) == 0) continue;  // nothing to lose
      const std::size_t parity = layout.block_parity(b);
      const auto& worst = worst_[b];
      // Largest e with worst[e] ≤ parity (erasures), and with 2·worst[e] ≤ parity (errors).
      const auto erasures = std::upper_bound(worst.begin(), worst.end(), parity) - worst.begin() - 1;
      const auto errors = std::upper_bound(worst.begin(), worst.end(), parity / 2) - worst.begin() - 1;
      r.erasures_survived = std::min(r.erasures_survived, static_cast<std::size_t>(erasures));
      r.errors_survived = std::min(r.errors_survived, static_cast<std::size_t>(errors));
    }
    r.random_erasures_survived = random_survived(layout, 1, r.erasures_survived);
    r.random_errors_survived = random_survived(layout, 2, r.errors_survived);
    return r;
  }

 private:
  /// P(X > limit) for X hypergeometric: `damaged` of all slots drawn, `touching` of them marked.
  double tail(std::size_t touching, std::size_t damaged, std::size_t limit) const {
    const std::size_t top = std::min(touching, damaged);
    if (limit >= top) return 0.0;
    const std::size_t others = slots_ - touching;
    const std::size_t from = std::max(limit + 1, damaged > others ? damaged - others : 0);
    const auto log_choose = [&](std::size_t n, std::size_t k) {
      return log_factorial_[n] - log_factorial_[k] - log_factorial_[n - k];
    };
    const double log_total = log_choose(slots_, damaged);
    double sum = 0.0;
    for (std::size_t x = from; x <= top; ++x) {
      sum += std::exp(log_choose(touching, x) + log_choose(others, damaged - x) - log_total);
    }
    return sum;
  }

  /// Largest number of randomly placed damaged slots that fail with probability ≤ the bound;
  /// `unit` is 1 for erasures, 2 for errors (an error costs two parity bytes). At least `guaranteed`.
  std::size_t random_survived(const Layout& layout, std::size_t unit, std::size_t guaranteed) const {
    const auto failure = [&](std::size_t damaged) {
      double p = 0.0;
      for (std::size_t b = 0; b < layout.blocks; ++b) {
        if (layout.block_data(b) == 0) continue;
        // A block fails only if more of its symbols are hit than its parity pays for at the widest.
        p += tail(touching_[b], damaged, layout.block_parity(b) / (unit * widest_[b]));
      }
      return p;
    };
    std::size_t lo = guaranteed, hi = slots_;  // failure() grows with the damage: bisect
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo + 1) / 2;
      if (failure(mid) <= random_damage_failure_bound) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }

  std::size_t slots_;
  std::vector<std::vector<std::size_t>> worst_;  ///< per block, prefix sums of sorted byte counts
  std::vector<std::size_t> touching_;            ///< per block, symbols that touch it
  std::vector<std::size_t> widest_;              ///< per block, most of its bytes one symbol touches
  std::vector<double> log_factorial_;            ///< ln i!, i = 0..slots
};

/// Truncated keyed BLAKE2b over the plaintext frame and the cover.
std::vector<std::uint8_t> frame_mac(const CoverKeys& keys, std::span<const std::uint8_t> payload,
                                    const CoverFingerprint& cover, std::size_t mac_bytes) {
  static constexpr char label[] = "knotmark frame v1";
  const std::array<std::uint8_t, header_bytes> header = {frame_version, static_cast<std::uint8_t>(payload.size())};
  crypto_generichash_state state;
  crypto_generichash_init(&state, keys.mac.data(), keys.mac.size(), mac_state_bytes);
  crypto_generichash_update(&state, reinterpret_cast<const unsigned char*>(label), sizeof label);
  crypto_generichash_update(&state, header.data(), header.size());
  crypto_generichash_update(&state, payload.data(), payload.size());
  crypto_generichash_update(&state, cover.data(), cover.size());
  std::array<std::uint8_t, mac_state_bytes> full;
  crypto_generichash_final(&state, full.data(), full.size());
  return std::vector<std::uint8_t>(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(mac_bytes));
}

/// XORs the payload keystream over `data`; the nonce is the frame's tag (synthetic IV), so different
/// payloads under one key and cover get unrelated keystreams.
void xor_payload_stream(const CoverKeys& keys, std::span<const std::uint8_t> tag, std::span<std::uint8_t> data) {
  std::array<std::uint8_t, nonce_bytes> nonce{};
  std::copy(tag.begin(), tag.end(), nonce.begin());
  crypto_stream_xchacha20_xor(data.data(), data.data(), data.size(), nonce.data(), keys.payload.data());
}

std::array<std::uint8_t, header_bytes> header_mask(const CoverKeys& keys) {
  KeyStream stream(keys.header);
  return {stream.next_byte(), stream.next_byte()};
}

/// version ^ h0 | length ^ h1 | payload encrypted | tag
std::vector<std::uint8_t> build_frame(std::span<const std::uint8_t> payload, const CoverKeys& keys,
                                      const CoverFingerprint& cover, std::size_t mac_bytes) {
  const std::vector<std::uint8_t> tag = frame_mac(keys, payload, cover, mac_bytes);
  const auto mask = header_mask(keys);
  std::vector<std::uint8_t> frame;
  frame.reserve(frame_size(payload.size(), mac_bytes));
  frame.push_back(frame_version ^ mask[0]);
  frame.push_back(static_cast<std::uint8_t>(payload.size()) ^ mask[1]);
  frame.insert(frame.end(), payload.begin(), payload.end());
  xor_payload_stream(keys, tag, std::span(frame).subspan(header_bytes));
  frame.insert(frame.end(), tag.begin(), tag.end());
  return frame;
}

/// The symbol on each slot for a frame: RS code, whiten, cut into symbols, permute.
std::vector<std::uint32_t> place_frame(std::span<const std::uint8_t> frame, const Layout& layout,
                                       const CoverKeys& keys, std::span<const std::uint32_t> perm, int bits) {
  const std::size_t slots = perm.size();
  std::vector<std::uint8_t> stream = codec::rs_encode(frame, layout);
  stream.resize(codec::stream_bytes(slots, bits), 0);  // padding bits of the last symbol
  KeyStream whitening(keys.whitening);
  for (auto& byte : stream) byte ^= whitening.next_byte();
  const std::vector<std::uint32_t> symbols = codec::bytes_to_symbols(stream, slots, bits);
  std::vector<std::uint32_t> on_slots(slots);
  for (std::size_t k = 0; k < slots; ++k) on_slots[perm[k]] = symbols[k];
  return on_slots;
}

std::string number_text(double value) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%g", value);
  return text.data();
}

std::string slots_text(std::size_t slots, int bits) {
  return std::to_string(slots) + " slots of " + std::to_string(bits) + " bits (" +
         std::to_string(codeword_bytes(slots, bits)) + " codeword bytes)";
}

/// The received codeword bytes (whitening removed) and which of them are erased, by block.
struct Received {
  std::vector<std::uint8_t> bytes;
  std::vector<std::vector<int>> erasures;  ///< per block, positions within the block
  std::vector<bool> erased;                ///< per codeword byte
};

Received receive(std::span<const std::optional<std::uint32_t>> slot_symbols, const CoverKeys& keys,
                 std::span<const std::uint32_t> perm, int bits) {
  const std::size_t slots = slot_symbols.size();
  const std::size_t bytes = codeword_bytes(slots, bits);
  const std::size_t blocks = codec::blocks_for(bytes);
  std::vector<std::uint32_t> symbols(slots, 0);
  Received in;
  in.erased.assign(bytes, false);
  for (std::size_t k = 0; k < slots; ++k) {
    const auto& read = slot_symbols[perm[k]];
    if (read) {
      symbols[k] = *read;
      continue;
    }
    const codec::ByteSpan span = codec::bytes_of_symbol(k, bits);
    for (std::size_t j = span.first; j <= span.last && j < bytes; ++j) in.erased[j] = true;
  }
  in.bytes = codec::symbols_to_bytes(symbols, bits);
  KeyStream whitening(keys.whitening);
  for (auto& byte : in.bytes) byte ^= whitening.next_byte();
  in.bytes.resize(bytes);
  in.erasures.resize(blocks);
  for (std::size_t j = 0; j < bytes; ++j) {
    if (in.erased[j]) in.erasures[j % blocks].push_back(static_cast<int>(j / blocks));
  }
  return in;
}

/// Decodes blocks on demand; a block's decoding depends only on how many data bytes it has, so
/// frame lengths that agree on a block share its result.
class BlockDecoder {
 public:
  explicit BlockDecoder(const Received& in) : in_(in), blocks_(in.erasures.size()) {}

  /// The corrected block `b` with `data` data bytes, or null when it does not decode.
  const std::vector<std::uint8_t>* block(const Layout& layout, std::size_t b) {
    const std::size_t data = layout.block_data(b);
    auto [it, inserted] = memo_.try_emplace({b, data});
    if (!inserted) return it->second ? &*it->second : nullptr;
    const std::size_t length = layout.block_length(b);
    std::vector<std::uint8_t> block(length);
    if (data == 0) {  // the all-zero block: known without reading
      it->second = std::move(block);
      return &*it->second;
    }
    for (std::size_t i = 0; i < length; ++i) block[i] = in_.bytes[b + i * blocks_];
    if (BlockCode(length, length - data).decode(block, in_.erasures[b])) it->second = std::move(block);
    return it->second ? &*it->second : nullptr;
  }

 private:
  const Received& in_;
  std::size_t blocks_;
  std::map<std::pair<std::size_t, std::size_t>, std::optional<std::vector<std::uint8_t>>> memo_;
};

/// The plaintext payload if the frame of `payload_size` bytes decodes, passes the header check and
/// verifies; the header check runs first, on the blocks that hold bytes 0 and 1 only.
std::optional<std::vector<std::uint8_t>> try_frame_length(BlockDecoder& decoder, const Layout& layout,
                                                          std::size_t payload_size, const CoverKeys& keys,
                                                          const CoverFingerprint& cover, std::size_t mac_bytes) {
  const std::size_t blocks = layout.blocks;
  auto frame_byte = [&](std::size_t f) -> std::optional<std::uint8_t> {
    const auto* block = decoder.block(layout, f % blocks);
    if (block == nullptr) return std::nullopt;
    return (*block)[f / blocks];
  };
  const auto mask = header_mask(keys);
  const auto version = frame_byte(0);
  if (!version || (*version ^ mask[0]) != frame_version) return std::nullopt;
  const auto length = frame_byte(1);
  if (!length || (*length ^ mask[1]) != payload_size) return std::nullopt;
  std::vector<std::uint8_t> frame(layout.frame_bytes);
  for (std::size_t f = 0; f < frame.size(); ++f) {
    const auto byte = frame_byte(f);
    if (!byte) return std::nullopt;
    frame[f] = *byte;
  }
  std::vector<std::uint8_t> payload(frame.begin() + header_bytes, frame.begin() + static_cast<std::ptrdiff_t>(header_bytes + payload_size));
  const std::span<const std::uint8_t> tag = std::span(frame).subspan(header_bytes + payload_size);
  xor_payload_stream(keys, tag, payload);
  const std::vector<std::uint8_t> expected = frame_mac(keys, payload, cover, mac_bytes);
  if (sodium_memcmp(expected.data(), tag.data(), mac_bytes) != 0) return std::nullopt;
  return payload;
}

}  // namespace

Result<Capacity> capacity(std::size_t slots, const CodecParams& params) {
  auto checked = check_params(params);
  if (!checked) return Unexpected(checked.error());
  if (auto ok = check_slots(slots); !ok) return Unexpected(ok.error());
  const auto [bits, mac_bytes] = *checked;
  Capacity c;
  c.slots = slots;
  c.symbol_bits = bits;
  c.codeword_bytes = codeword_bytes(slots, bits);
  c.blocks = codec::blocks_for(c.codeword_bytes);
  c.erasures_required = erasures_required(slots, params.min_redundancy);
  if (c.codeword_bytes < frame_size(1, mac_bytes)) return c;
  c.max_payload_any = std::min(max_payload_bytes, c.codeword_bytes - frame_size(0, mac_bytes));
  const DamageTable damage(slots, bits);
  const auto at = [&, mac = mac_bytes](std::size_t length) {  // clang 14 cannot capture a binding
    return damage.robustness(Layout(c.codeword_bytes, frame_size(length, mac)));
  };
  const auto allowed = [&](const Robustness& r) {
    return params.accept_low_redundancy || r.random_erasures_survived >= c.erasures_required;
  };
  // Robustness falls as the payload grows: bisect for the longest allowed length.
  if (!allowed(at(1))) return c;
  std::size_t lo = 1, hi = c.max_payload_any;
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo + 1) / 2;
    if (allowed(at(mid))) lo = mid;
    else hi = mid - 1;
  }
  const Robustness r = at(lo);
  c.max_payload = lo;
  c.erasures_survived = r.erasures_survived;
  c.errors_survived = r.errors_survived;
  c.random_erasures_survived = r.random_erasures_survived;
  c.random_errors_survived = r.random_errors_survived;
  return c;
}

Result<Robustness> robustness(std::size_t slots, std::size_t payload_size, const CodecParams& params) {
  auto checked = check_params(params);
  if (!checked) return Unexpected(checked.error());
  if (auto ok = check_slots(slots); !ok) return Unexpected(ok.error());
  const auto [bits, mac_bytes] = *checked;
  if (payload_size == 0 || payload_size > max_payload_bytes) {
    return fail(Errc::invalid_argument, "a payload has 1.." + std::to_string(max_payload_bytes) + " bytes, not " +
                                            std::to_string(payload_size));
  }
  const std::size_t bytes = codeword_bytes(slots, bits);
  if (bytes < frame_size(1, mac_bytes)) {
    return fail(Errc::no_capacity, slots_text(slots, bits) + " cannot hold a mark: the shortest (1-byte payload, " +
                                       std::to_string(params.mac_bits) + "-bit MAC) needs " +
                                       std::to_string(frame_size(1, mac_bytes)) + " bytes");
  }
  if (bytes < frame_size(payload_size, mac_bytes)) {
    return fail(Errc::message_too_long,
                "payload of " + std::to_string(payload_size) + " bytes; " + slots_text(slots, bits) +
                    " carry at most " + std::to_string(std::min(max_payload_bytes, bytes - frame_size(0, mac_bytes))) +
                    " bytes with no redundancy at all");
  }
  return DamageTable(slots, bits).robustness(Layout(bytes, frame_size(payload_size, mac_bytes)));
}

Result<std::vector<std::uint32_t>> encode(std::span<const std::uint8_t> payload, const SecretKey& key,
                                          const CoverFingerprint& cover, std::size_t slots,
                                          const CodecParams& params) {
  codec::ensure_sodium();
  auto checked = check_params(params);
  if (!checked) return Unexpected(checked.error());
  const auto [bits, mac_bytes] = *checked;
  if (slots == 0) return fail(Errc::no_capacity, "the model has no slots");
  auto r = robustness(slots, payload.size(), params);
  if (!r) {
    if (r.error().code != Errc::message_too_long) return Unexpected(std::move(r).error());
    auto c = capacity(slots, params);
    return fail(Errc::message_too_long, r.error().message + "; at most " + std::to_string(c->max_payload) +
                                             " bytes that survive the loss of " +
                                             std::to_string(c->erasures_required) + " slots");
  }
  const std::size_t required = erasures_required(slots, params.min_redundancy);
  if (r->random_erasures_survived < required && !params.accept_low_redundancy) {
    auto c = capacity(slots, params);
    return fail(Errc::low_redundancy,
                "a " + std::to_string(payload.size()) + "-byte payload on " + slots_text(slots, bits) +
                    " survives the loss of " + std::to_string(r->random_erasures_survived) + " slots (any " +
                    std::to_string(r->erasures_survived) + " even if aimed), fewer than the " +
                    std::to_string(required) + " required (min_redundancy " + number_text(params.min_redundancy) +
                    "); " +
                    (c->max_payload > 0 ? "the longest payload that meets it has " + std::to_string(c->max_payload) + " bytes"
                                        : std::string("no payload meets it on this model")) +
                    "; set accept_low_redundancy to embed anyway");
  }
  CoverKeys keys;
  codec::derive_cover_keys(key, cover, keys);
  const std::vector<std::uint8_t> frame = build_frame(payload, keys, cover, mac_bytes);
  const Layout layout(codeword_bytes(slots, bits), frame.size());
  const std::vector<std::uint32_t> perm = codec::slot_permutation(slots, keys.permutation);
  return place_frame(frame, layout, keys, perm, bits);
}

Result<Decoded> decode(std::span<const std::optional<std::uint32_t>> slot_symbols, const SecretKey& key,
                       const CoverFingerprint& cover, const CodecParams& params, std::size_t payload_size) {
  codec::ensure_sodium();
  auto checked = check_params(params);
  if (!checked) return Unexpected(checked.error());
  const auto [bits, mac_bytes] = *checked;
  const std::size_t slots = slot_symbols.size();
  if (auto ok = check_slots(slots); !ok) return Unexpected(ok.error());
  for (std::size_t s = 0; s < slots; ++s) {
    if (slot_symbols[s] && *slot_symbols[s] >= (std::uint32_t{1} << bits)) {
      return fail(Errc::invalid_argument, "slot " + std::to_string(s) + " holds " + std::to_string(*slot_symbols[s]) +
                                              ", not a " + std::to_string(bits) + "-bit symbol");
    }
  }
  if (payload_size > max_payload_bytes) {
    return fail(Errc::invalid_argument, "a payload has at most " + std::to_string(max_payload_bytes) + " bytes, not " +
                                            std::to_string(payload_size));
  }
  const std::size_t bytes = codeword_bytes(slots, bits);
  if (bytes < frame_size(std::max<std::size_t>(payload_size, 1), mac_bytes)) {
    return fail(Errc::no_valid_mark, slots_text(slots, bits) + " are too few to hold " +
                                         (payload_size > 0 ? "a " + std::to_string(payload_size) + "-byte mark"
                                                           : std::string("any mark")));
  }
  CoverKeys keys;
  codec::derive_cover_keys(key, cover, keys);
  const std::vector<std::uint32_t> perm = codec::slot_permutation(slots, keys.permutation);
  const Received in = receive(slot_symbols, keys, perm, bits);
  BlockDecoder decoder(in);

  // Every payload length the slots can hold is a candidate; the one that the received header
  // names (when codeword bytes 0 and 1, the frame's header, were read) goes first, which makes an
  // undamaged decode one attempt.
  const std::size_t longest = std::min(max_payload_bytes, bytes - frame_size(0, mac_bytes));
  std::vector<std::size_t> candidates;
  const auto mask = header_mask(keys);
  if (payload_size > 0) {
    candidates.push_back(payload_size);
  } else if (!in.erased[0] && !in.erased[1] && (in.bytes[0] ^ mask[0]) == frame_version) {
    const std::size_t hinted = in.bytes[1] ^ mask[1];
    if (hinted >= 1 && hinted <= longest) candidates.push_back(hinted);
  }
  for (std::size_t length = 1; length <= longest && payload_size == 0; ++length) {
    if (candidates.empty() || candidates.front() != length) candidates.push_back(length);
  }
  for (const std::size_t length : candidates) {
    const Layout layout(bytes, frame_size(length, mac_bytes));
    auto payload = try_frame_length(decoder, layout, length, keys, cover, mac_bytes);
    if (!payload) continue;
    Decoded out;
    out.robustness = DamageTable(slots, bits).robustness(layout);
    const std::vector<std::uint32_t> expected =
        place_frame(build_frame(*payload, keys, cover, mac_bytes), layout, keys, perm, bits);
    out.slots.resize(slots);
    for (std::size_t s = 0; s < slots; ++s) {
      if (!slot_symbols[s]) {
        out.slots[s] = SlotRead::erased;
        ++out.erasures;
      } else if (*slot_symbols[s] != expected[s]) {
        out.slots[s] = SlotRead::corrected;
        ++out.corrected;
      } else {
        out.slots[s] = SlotRead::ok;
      }
    }
    out.payload = std::move(*payload);
    return out;
  }
  return fail(Errc::no_valid_mark, "no valid mark under this key and cover in " + slots_text(slots, bits) +
                                       " (wrong key or cover, an unmarked model, or more damage than the code corrects)");
}

}  // namespace knotmark
