#include "find_mark.h"

#include <algorithm>

namespace knotmark::app {

void add_cover_source(CLI::App& cmd, CoverSource& source) {
  auto* original = cmd.add_option("--original", source.original, "The unmarked original (cover) STEP file");
  auto* registry = cmd.add_option("--registry", source.registry, "Registry database that knows the cover");
  original->excludes(registry);
  cmd.require_option(1, 0);
}

namespace {

std::optional<MarkEntry> registry_mark(Registry& registry, std::int64_t cover_id, const SecretKey& key,
                                       const std::vector<std::uint8_t>& payload) {
  auto marks = registry.marks(cover_id, key_id(key));
  if (!marks) return std::nullopt;
  for (MarkEntry& m : *marks)
    if (m.payload == payload) return std::move(m);
  return std::nullopt;
}

nlohmann::json settings_json(const MarkSettings& s) {
  return {{"bits", s.bits}, {"offset_range", {s.min_rel, s.max_rel}}, {"mac_bits", s.mac_bits}};
}

}  // namespace

nlohmann::json settings_json(const Found& found) {
  nlohmann::json doc = settings_json(found.cover.record.settings);
  doc["from"] = found.settings_from_registry ? "registry" : "flags";
  if (found.given_settings_ignored) doc["ignored"] = settings_json(found.options.settings);
  return doc;
}

Result<Found> find_mark(const std::string& suspect_path, const CoverSource& source, const MarkFlags& flags,
                        SuspectUse use) {
  if (source.original.empty() == source.registry.empty())
    return fail(Errc::invalid_argument, "give the cover with --original FILE or --registry DB");
  auto parsed = mark_options(flags);
  if (!parsed) return Unexpected(parsed.error());
  const MarkOptions& options = *parsed;
  auto loaded_key = load_key(flags);
  if (!loaded_key) return Unexpected(loaded_key.error());
  const SecretKey& key = *loaded_key;
  auto suspect = Suspect::read(suspect_path, use);
  if (!suspect) return Unexpected(suspect.error());

  if (!source.original.empty()) {
    auto cover = read_cover(source.original, options);
    if (!cover) return Unexpected(cover.error());
    Found found{options, false, false, std::move(*suspect), std::move(*cover), std::nullopt, {}, std::nullopt};
    auto extraction = extract(found.suspect, found.cover, key);
    if (extraction) found.extraction = std::move(*extraction);
    else found.why_not = extraction.error();
    if (!extraction && extraction.error().code == Errc::no_valid_mark && !flags.settings_given)
      found.why_not.message += " (read with the default settings: a mark made with other --bits, --offset-range "
                               "or --mac-bits needs them again with --original, or a registry that recorded them)";
    return found;
  }

  auto registry = Registry::open_existing(source.registry);
  if (!registry) return Unexpected(registry.error());
  auto candidates = registry->find_covers(suspect->fingerprints());
  if (!candidates) return Unexpected(candidates.error());
  // A suspect moved or rescaled as a whole shares no fingerprint: rank covers by net structure
  // too, after those (extraction registers the suspect to each candidate's frame).
  auto by_structure = registry->find_covers_by_structure(suspect->structure_keys());
  if (!by_structure) return Unexpected(by_structure.error());
  for (const CoverMatch& m : *by_structure)
    if (std::none_of(candidates->begin(), candidates->end(), [&](const CoverMatch& c) { return c.cover_id == m.cover_id; }))
      candidates->push_back(m);
  if (candidates->empty())
    return fail(Errc::no_valid_mark, "the registry knows no cover that shares a B-spline primitive with " + suspect_path);
  // Best-matching cover first; the others are tried only when it yields no mark under this key.
  // Each record is read with the settings it was marked with; flags that differ are ignored.
  Found found{options, true, false, std::move(*suspect), {}, std::nullopt, {}, std::nullopt};
  auto read_with = [&](const Cover& cover) {
    found.given_settings_ignored = flags.settings_given && !read_alike(cover.record.settings, options.settings);
  };
  std::optional<Cover> best;
  for (const CoverMatch& match : *candidates) {
    auto entry = registry->cover(match.cover_id);
    if (!entry) return Unexpected(entry.error());
    Cover cover{std::move(entry->record), entry->fingerprint, entry->source_name, entry->source_hash};
    auto extraction = extract(found.suspect, cover, key);
    // A record from before the settings were stored says the defaults; a mark made then with other
    // flags is read with those flags when they are given again.
    if (!extraction && extraction.error().code == Errc::no_valid_mark && flags.settings_given &&
        !read_alike(cover.record.settings, options.settings)) {
      Cover with_flags = cover;
      with_flags.record.settings = options.settings;
      if (auto again = extract(found.suspect, with_flags, key)) {
        extraction = std::move(again);
        cover = std::move(with_flags);
        found.settings_from_registry = false;
      }
    }
    if (extraction) {
      read_with(cover);
      found.mark = registry_mark(*registry, match.cover_id, key, extraction->decoded.payload);
      found.extraction = std::move(*extraction);
      found.cover = std::move(cover);
      return found;
    }
    if (!best) {
      found.why_not = extraction.error();
      best = std::move(cover);
    }
  }
  read_with(*best);
  found.cover = std::move(*best);
  return found;
}

}  // namespace knotmark::app
