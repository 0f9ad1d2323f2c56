#include "trial.h"

#include <array>
#include <chrono>
#include <cstdlib>
#include <sstream>

#include "attacks.h"

namespace knotmark::robust {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::span<const std::uint8_t> message_bytes() {
  return {reinterpret_cast<const std::uint8_t*>(trial_message), sizeof trial_message - 1};
}

/// Reads `suspect_path` against `cover`, compares every slot with `truth` and decodes under `key`
/// (what knotmark::extract does, with the per-slot evidence kept when decoding fails).
void read_and_decode(Outcome& o, const fs::path& suspect_path, const Cover& cover,
                     const std::vector<std::optional<std::uint32_t>>& truth, const SecretKey& key) {
  auto suspect = Suspect::read(suspect_path);
  if (!suspect) {
    o.note = "unreadable: " + suspect.error().message;
    return;
  }
  o.readable = true;
  // knotmark::extract itself (it may try several registrations of a moved symmetric part); its
  // evidence when it finds the mark, else the preferred reading's.
  auto extraction = extract(*suspect, cover, key);
  auto evidence = extraction ? Result<std::vector<SlotEvidence>>(extraction->evidence) : read_slots(*suspect, cover);
  if (!evidence) {
    o.note = "read_slots: " + evidence.error().message;
    return;
  }
  std::vector<std::optional<std::uint32_t>> symbols;
  o.slots = evidence->size();
  for (std::size_t k = 0; k < evidence->size(); ++k) {
    const SlotEvidence& e = (*evidence)[k];
    symbols.push_back(e.symbol);
    if (!e.symbol) {
      ++o.erased;
      ++o.erasures[e.erasure.empty() ? "erased" : e.erasure];
    } else if (k >= truth.size() || truth[k] != e.symbol) {
      ++o.wrong;
      ++o.erasures["wrong symbol"];
      if (!truth.empty() && o.wrong <= 4)  // which slots, for the report (truth empty: another cover)
        o.note += "slot " + std::to_string(k) + " read " + std::to_string(*e.symbol) + " not " +
                  std::to_string(truth[k].value_or(0)) + " (offset " + std::to_string(e.offset_rel) + "); ";
    }
  }
  if (!extraction) {
    if (o.note.empty()) o.note = to_string(extraction.error().code);
    return;
  }
  const Decoded* decoded = &extraction->decoded;
  const auto expected = message_bytes();
  o.recovered = std::equal(decoded->payload.begin(), decoded->payload.end(), expected.begin(), expected.end());
  o.wrong_payload = !o.recovered;
}

}  // namespace

SecretKey trial_key(std::uint8_t tag) {
  std::array<std::uint8_t, SecretKey::size> bytes{};
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = std::uint8_t(tag * 37u + i * 11u + 5u);
  return SecretKey(bytes);
}

Result<MarkedCover> mark_cover(const fs::path& original, const fs::path& dir) {
  MarkedCover out;
  out.original = original;
  out.marked = dir / ("marked-" + original.filename().string());
  auto inspection = inspect_file(original);
  if (!inspection) return Unexpected(inspection.error());
  out.max_payload = inspection->capacity.max_payload;
  const auto start = Clock::now();
  auto summary = embed_file(original, out.marked, message_bytes(), trial_key(1));
  if (!summary) return Unexpected(summary.error());
  out.embed_seconds = since(start);
  out.cover = summary->cover;
  auto suspect = Suspect::read(out.marked);
  if (!suspect) return Unexpected(suspect.error());
  auto evidence = read_slots(*suspect, out.cover);
  if (!evidence) return Unexpected(evidence.error());
  for (const SlotEvidence& e : *evidence) out.truth.push_back(e.symbol);
  auto clean = extract(*suspect, out.cover, trial_key(1));
  if (!clean || clean->decoded.erasures != 0 || clean->decoded.corrected != 0)
    return fail(Errc::internal, "the clean marked copy does not read back undamaged");
  return out;
}

Outcome run_attack(const MarkedCover& mark, const std::string& id, const fs::path& dir, std::uint64_t seed) {
  Outcome o;
  o.attack = id;
  o.file = mark.original.filename().string();
  const auto start = Clock::now();
  const Attack* attack = find_attack(id);
  if (!attack) {
    o.note = "unknown attack";
    return o;
  }
  const fs::path out = dir / (id + "-" + mark.original.stem().string() + ".step");
  auto applied = attack->apply({mark.marked, mark.original, seed}, out);
  if (!applied) {
    o.note = "attack failed: " + applied.error().message;
  } else {
    o.applied = true;
    read_and_decode(o, out, mark.cover, mark.truth, trial_key(1));
  }
  std::error_code ec;
  if (!std::getenv("KNOTMARK_ROBUSTNESS_KEEP")) fs::remove(out, ec);  // keep them to look at
  o.seconds = since(start);
  return o;
}

Outcome run_control(const MarkedCover& mark, const std::string& id, const Cover* other) {
  Outcome o;
  o.attack = id;
  o.file = mark.original.filename().string();
  o.applied = true;
  const auto start = Clock::now();
  if (id == "wrong_key") {
    read_and_decode(o, mark.marked, mark.cover, mark.truth, trial_key(2));
  } else if (id == "unmarked") {
    read_and_decode(o, mark.original, mark.cover, mark.truth, trial_key(1));
  } else if (id == "other_cover" && other) {
    read_and_decode(o, mark.marked, *other, {}, trial_key(1));
  } else {
    o.applied = false;
    o.note = "unknown control or no other cover";
  }
  o.seconds = since(start);
  return o;
}

std::string to_tsv(const Outcome& o) {
  std::ostringstream os;
  std::string reasons;
  for (const auto& [reason, count] : o.erasures) reasons += (reasons.empty() ? "" : ";") + reason + "=" + std::to_string(count);
  std::string note = o.note;
  for (char& c : note)
    if (c == '\t' || c == '\n') c = ' ';
  os << o.file << '\t' << o.attack << '\t' << o.applied << '\t' << o.readable << '\t' << o.recovered << '\t'
     << o.wrong_payload << '\t' << o.slots << '\t' << o.erased << '\t' << o.wrong << '\t' << reasons << '\t'
     << o.seconds << '\t' << note;
  return os.str();
}

std::optional<Outcome> from_tsv(const std::string& line) {
  std::vector<std::string> f;
  std::size_t start = 0;
  while (true) {
    const std::size_t tab = line.find('\t', start);
    f.push_back(line.substr(start, tab - start));
    if (tab == std::string::npos) break;
    start = tab + 1;
  }
  if (f.size() != 12) return std::nullopt;
  Outcome o;
  o.file = f[0];
  o.attack = f[1];
  o.applied = f[2] == "1";
  o.readable = f[3] == "1";
  o.recovered = f[4] == "1";
  o.wrong_payload = f[5] == "1";
  o.slots = std::stoul(f[6]);
  o.erased = std::stoul(f[7]);
  o.wrong = std::stoul(f[8]);
  std::istringstream reasons(f[9]);
  for (std::string item; std::getline(reasons, item, ';');)
    if (const auto eq = item.find('='); eq != std::string::npos) o.erasures[item.substr(0, eq)] = std::stoul(item.substr(eq + 1));
  o.seconds = std::stod(f[10]);
  o.note = f[11];
  return o;
}

}  // namespace knotmark::robust
