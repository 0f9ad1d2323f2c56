// Matching a suspect's primitives to a record by control net, and reading one direction's map.
//
// Three passes: exact fingerprints; then sample poles within a tolerance (a coordinate that fell
// on the other side of a quantization boundary); then, for what is still unmatched, registration:
// a similarity (rotation, uniform scale, translation: a model moved and converted mm → inch)
// estimated from pairs of nets of the same structure, verified on the anchors of all primitives,
// and the sample-pole pass repeated in the registered frame. Knots and weights, which carry the
// mark, are untouched by a similarity, so reading works unchanged once the nets are paired.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "brep/model.h"
#include "brep/similarity.h"

namespace knotmark::brep {
namespace {

/// Tolerant fallback: sample poles may differ by net_match_tolerance_rel of the model size; two
/// different nets whose eight corner and mid-edge poles all agree this closely are told apart by
/// their anchors, or left unmatched.
constexpr double match_tolerance_rel = net_match_tolerance_rel;
/// A registration hypothesis (from one pair of nets) is checked on anchors with the same
/// tolerance: a small net's eight sample poles fix the rotation less precisely than the whole
/// model does, so the inliers then refit it before the final pass.
constexpr double registration_check_rel = net_match_tolerance_rel;
/// A hypothesis must put at least this many cover anchors onto suspect anchors: a chance
/// alignment of three anchors within that tolerance by a wrong similarity is negligible.
constexpr std::size_t min_registration_inliers = 3;
/// Work bounds: how many rare cover primitives seed hypotheses, how many suspect nets each, and
/// how many registration rounds (an assembly flattened by IGES moves each instance separately).
constexpr std::size_t seed_primitives = 32;
constexpr std::size_t seed_candidates = 12;
constexpr int registration_rounds_max = 8;
constexpr std::size_t max_registration_candidates = 16;
/// The largest fit residual accepted, as a fraction of one bin of the offset code: a residual of
/// 1/16 bin leaves the offset, hence the symbol, decided by its bin; the code corrects the few
/// that fall across a bin edge (measured: docs/ROBUSTNESS.md, round8).
constexpr double fit_tolerance_bin_fraction = 1.0 / 16.0;

/// Two candidate nets whose samples both agree are told apart by their anchors only when the
/// runner-up is farther than the best by more than the best's own error: the best anchor's
/// distance measures how far the suspect's reals moved (rounding moves both candidates' anchors
/// alike), so a runner-up at 1e-4 while the best is at 1e-9 (two faces of a 0.1 mm thin part
/// rounded to 8 digits: m5stack Stamp_C6LoRa) is no tie. Never less than the fingerprint quantum
/// (1e-9 of the model size, here as a fraction of `tol`), never more than `tol` itself.
constexpr double ambiguity_error_factor = 2.0;
constexpr double ambiguity_floor_of_tol = 1e-9 / match_tolerance_rel;

/// Two tied candidates that carry the same knots and weights in the cover's layout (affinely
/// normalised knots, weights up to one common factor) read the same symbols, so the tie does not
/// matter: IGES writes an edge once per face, and OCCT's IGES reader, which does not sew, gives
/// each face its own copy of the edge's curve (m5stack Stamp-S3: 94 curves come back as 190, in
/// identical pairs at one anchor; only copies within the matching tolerance of the primitive's
/// own anchor count). 1e-9 of the domain is the fit's own default tolerance, far
/// inside one bin of any offset code, so twins that differ by more (two primitives marked with
/// different symbols) stay a tie.
constexpr double twin_data_tolerance = 1e-9;
/// ... and whose sample poles agree to this fraction of the matching tolerance (1e-12 of the
/// model size): an IGES copy is written from the same curve, so its poles are the same numbers.
constexpr double twin_pole_tolerance_rel = 1e-7;

double ambiguity_margin(double best_anchor_distance, double tol) {
  return std::min(tol, std::max(ambiguity_floor_of_tol * tol, ambiguity_error_factor * best_anchor_distance));
}

double distance(const Point3& a, const Point3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

double max_distance(const std::vector<Point3>& a, const std::vector<Point3>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, distance(a[i], b[i]));
  return d;
}

unsigned symmetry_bits(PrimitiveKind kind, unsigned k) {
  return kind == PrimitiveKind::surface ? k : (k == 0 ? 0u : 2u);
}

/// The knots (normalised onto [0, 1] in the cover's direction sense) and weights (divided by the
/// first) of suspect net `index` seen in the layout of cover primitive `r` under `orientation`:
/// what read_direction fits against the record.
struct MarkData {
  std::vector<KnotVector> directions;
  std::vector<double> weights;
};
MarkData mark_data(const PrimitiveRecord& r, const StegoNets& nets, std::size_t index, std::uint8_t orientation) {
  MarkData d;
  WeightGrid w;
  std::vector<KnotVector> stego;
  if (index < nets.surfaces.size()) {
    const auto& s = *nets.surfaces[index];
    stego = {u_knots(s), v_knots(s)};
    w = without_repeated(weights_of(s), repeated_rows(s));
  } else {
    const auto& c = *nets.curves[index - nets.surfaces.size()];
    stego = {knots_of(c)};
    w = weights_of(c);
  }
  const std::vector<Direction> dirs =
      r.kind == PrimitiveKind::surface ? std::vector<Direction>{Direction::u, Direction::v} : std::vector<Direction>{Direction::u};
  for (Direction dir : dirs) {
    const DirectionMatch where = match_direction(r.kind, r.orientation, orientation, dir);
    KnotVector k = stego[where.stego_dir == Direction::u ? 0 : stego.size() - 1];
    if (where.reversed) k = reversed(k);
    const Interval dom = k.domain();
    for (double& x : k.knots) x = dom.length() > 0 ? (x - dom.lo) / dom.length() : x;
    d.directions.push_back(std::move(k));
  }
  d.weights = weights_in_cover_layout(w, r.kind, r.orientation, orientation).w;
  const double first = d.weights.empty() || d.weights.front() == 0 ? 1.0 : d.weights.front();
  for (double& x : d.weights) x /= first;
  return d;
}

bool same_mark_data(const MarkData& a, const MarkData& b) {
  if (a.directions.size() != b.directions.size() || a.weights.size() != b.weights.size()) return false;
  for (std::size_t i = 0; i < a.directions.size(); ++i) {
    const KnotVector &x = a.directions[i], &y = b.directions[i];
    if (x.degree != y.degree || x.mults != y.mults || x.knots.size() != y.knots.size()) return false;
    for (std::size_t k = 0; k < x.knots.size(); ++k)
      if (std::abs(x.knots[k] - y.knots[k]) > twin_data_tolerance) return false;
  }
  for (std::size_t i = 0; i < a.weights.size(); ++i)
    if (std::abs(a.weights[i] - b.weights[i]) > twin_data_tolerance * std::abs(a.weights[i])) return false;
  return true;
}

/// The suspect's nets with their sample poles under every symmetry, computed once.
struct SuspectNets {
  const StegoNets& nets;
  std::vector<std::vector<std::vector<Point3>>> samples;  // [net][symmetry k]
  std::size_t size() const { return samples.size(); }
  bool is_surface(std::size_t i) const { return i < nets.surfaces.size(); }
};

SuspectNets suspect_of(const StegoNets& nets) {
  SuspectNets s{nets, {}};
  const std::size_t n = nets.surfaces.size() + nets.curves.size();
  s.samples.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool surface = s.is_surface(i);
    for (unsigned k = 0; k < (surface ? 8u : 2u); ++k)
      s.samples[i].push_back(surface ? samples_under(*nets.surfaces[i], k)
                                     : samples_under(*nets.curves[i - nets.surfaces.size()], symmetry_bits(PrimitiveKind::curve, k)));
  }
  return s;
}

/// The sample-pole pass, with the suspect seen through `to_cover` (suspect frame → cover frame).
/// Among nets whose samples agree within `tol` in some orientation, the nearest anchor decides
/// (several nets can share corner and mid-edge poles); when two nets are equally near (within
/// ambiguity_margin), the primitive stays unmatched rather than guessed (a guess that swaps two
/// slots costs two errors where an erasure costs one), unless every tied net carries the best's
/// knots and weights (same_mark_data: copies of one net, which read alike), in the passes that
/// `copies_read_alike` (the unmoved ones: a registration of what is left of a symmetric part can
/// be one of its self-maps, and would pair a primitive with its mirror image's copies, as on
/// occt__trj6_k1-td-214 rounded). Returns how many primitives it matched.
std::size_t tolerant_pass(const CoverRecord& record, const SuspectNets& suspect, const Similarity& to_cover, double tol,
                          std::vector<bool>& used, std::vector<std::optional<Match>>& out, bool copies_read_alike = false) {
  std::size_t matched = 0;
  std::vector<std::vector<std::vector<Point3>>> moved(suspect.size());
  std::vector<Point3> anchors(suspect.size());
  for (std::size_t i = 0; i < suspect.size(); ++i) {
    if (used[i]) continue;
    anchors[i] = to_cover.apply(suspect.nets.anchors[i]);
    for (const auto& set : suspect.samples[i]) {
      moved[i].emplace_back();
      for (const Point3& p : set) moved[i].back().push_back(to_cover.apply(p));
    }
  }
  for (std::size_t p = 0; p < record.primitives.size(); ++p) {
    if (out[p]) continue;
    const PrimitiveRecord& r = record.primitives[p];
    struct Candidate {
      std::size_t net;
      std::vector<std::uint8_t> bits;  ///< every orientation within tol, the nearest first
      unsigned k = 0;                  ///< the symmetry index of the nearest, into moved[net]
      double anchor_d, sample_d;
    };
    std::vector<Candidate> candidates;
    for (std::size_t i = 0; i < suspect.size(); ++i) {
      if (used[i] || !same_structure(r, suspect.nets, i)) continue;
      // A net symmetric in its eight samples (a square patch) fits in several orientations, and
      // noise decides which is nearest: all go to the reading, which prefers the cover's own.
      std::vector<std::tuple<double, std::uint8_t, unsigned>> fits;
      for (unsigned k = 0; k < moved[i].size(); ++k) {
        const double d = max_distance(moved[i][k], r.sample_poles);
        if (d <= tol) fits.emplace_back(d, std::uint8_t(symmetry_bits(r.kind, k)), k);
      }
      if (fits.empty()) continue;
      std::sort(fits.begin(), fits.end());
      Candidate c{i, {}, std::get<2>(fits.front()), distance(anchors[i], r.anchor), std::get<0>(fits.front())};
      for (const auto& f : fits) c.bits.push_back(std::get<1>(f));
      candidates.push_back(std::move(c));
    }
    if (candidates.empty()) continue;
    std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
      return a.anchor_d < b.anchor_d || (a.anchor_d == b.anchor_d && a.sample_d < b.sample_d);
    });
    const Candidate& best = candidates.front();
    const double margin = ambiguity_margin(best.anchor_d, tol);
    bool tie = false;
    std::optional<MarkData> best_data;
    for (std::size_t k = 1; k < candidates.size() && !tie; ++k) {
      if (candidates[k].anchor_d - best.anchor_d > margin) break;
      // Copies read alike only where the primitive itself sits: twins whose anchors are far from
      // the primitive's (the same curve under edges elsewhere, occt__trj6_k1-td-214) stay a tie.
      if (!copies_read_alike || best.anchor_d > tol) { tie = true; break; }
      // Copies have the same poles, not merely poles within the tolerance (twin nets 1e-8 of the
      // size apart are two nets: occt__trj6_k1-td-214).
      if (max_distance(moved[best.net][best.k], moved[candidates[k].net][candidates[k].k]) > twin_pole_tolerance_rel * tol) {
        tie = true;
        break;
      }
      if (!best_data) best_data = mark_data(r, suspect.nets, best.net, best.bits.front());
      tie = !same_mark_data(*best_data, mark_data(r, suspect.nets, candidates[k].net, candidates[k].bits.front()));
    }
    if (tie) continue;
    used[best.net] = true;
    out[p] = Match{best.net, best.bits, false};
    ++matched;
  }
  return matched;
}

/// SuspectNets anchors sorted by x, for counting cover anchors that land on one.
struct AnchorIndex {
  std::vector<std::pair<double, std::size_t>> by_x;
  const std::vector<Point3>* anchors = nullptr;

  /// The nearest unused suspect anchor within tol of `a`, if any.
  std::optional<std::size_t> near(const Point3& a, double tol, const std::vector<bool>& used) const {
    auto it = std::lower_bound(by_x.begin(), by_x.end(), std::pair<double, std::size_t>{a[0] - tol, 0});
    std::optional<std::size_t> found;
    double best = tol;
    for (; it != by_x.end() && it->first <= a[0] + tol; ++it) {
      if (used[it->second]) continue;
      const double d = distance((*anchors)[it->second], a);
      if (d <= best) { best = d; found = it->second; }
    }
    return found;
  }
};

/// Cover anchors of the unmatched primitives put by `to_suspect` onto unused suspect anchors of a
/// net of the same structure, in primitive order.
struct Inliers {
  std::vector<Point3> cover, suspect;
  std::vector<std::size_t> nets;  ///< the suspect net of each pair
};
Inliers inliers(const CoverRecord& record, const SuspectNets& suspect, const AnchorIndex& index,
                const Similarity& to_suspect, double tol, const std::vector<std::optional<Match>>& out,
                const std::vector<bool>& used) {
  Inliers pairs;
  for (std::size_t p = 0; p < record.primitives.size(); ++p) {
    if (out[p]) continue;
    auto i = index.near(to_suspect.apply(record.primitives[p].anchor), tol, used);
    if (!i || !same_structure(record.primitives[p], suspect.nets, *i)) continue;
    pairs.cover.push_back(record.primitives[p].anchor);
    pairs.suspect.push_back(suspect.nets.anchors[*i]);
    pairs.nets.push_back(*i);
  }
  return pairs;
}

/// Pairs whose suspect nets come in the other order than their cover primitives.
std::size_t inversions(const std::vector<std::size_t>& nets) {
  std::size_t count = 0;
  for (std::size_t a = 0; a < nets.size(); ++a)
    for (std::size_t b = a + 1; b < nets.size(); ++b) count += nets[a] > nets[b];
  return count;
}

/// A similarity cover frame → suspect frame that explains the most unmatched primitives, seeded by
/// the rarest net structures (fewest same-structure candidates) and refitted on its inliers.
/// A symmetric part has several that explain all of them equally well (its symmetries composed
/// with the true motion), and geometry cannot tell them apart; among those, the one that keeps
/// the primitives closest to the order in which the suspect lists its nets is taken. That is a
/// guess: if it is wrong, slots read other slots' symbols and the MAC rejects the mark (no valid
/// mark, never a wrong payload; measured in docs/ROBUSTNESS.md).
std::vector<Similarity> register_suspect(const CoverRecord& record, const SuspectNets& suspect,
                                           const std::vector<bool>& used,
                                           const std::vector<std::optional<Match>>& out) {
  struct Seed {
    std::size_t primitive;
    std::vector<std::size_t> nets;
  };
  std::vector<Seed> seeds;
  for (std::size_t p = 0; p < record.primitives.size(); ++p) {
    if (out[p] || record.primitives[p].sample_poles.size() < 3) continue;
    Seed s{p, {}};
    for (std::size_t i = 0; i < suspect.size(); ++i)
      if (!used[i] && same_structure(record.primitives[p], suspect.nets, i)) s.nets.push_back(i);
    if (!s.nets.empty()) seeds.push_back(std::move(s));
  }
  // Rarest structure first; among equals, surfaces (eight samples spread over two directions).
  std::stable_sort(seeds.begin(), seeds.end(), [&](const Seed& a, const Seed& b) {
    const bool sa = record.primitives[a.primitive].kind == PrimitiveKind::surface;
    const bool sb = record.primitives[b.primitive].kind == PrimitiveKind::surface;
    return a.nets.size() != b.nets.size() ? a.nets.size() < b.nets.size() : sa > sb;
  });
  AnchorIndex index;
  index.anchors = &suspect.nets.anchors;
  for (std::size_t i = 0; i < suspect.size(); ++i) index.by_x.push_back({suspect.nets.anchors[i][0], i});
  std::sort(index.by_x.begin(), index.by_x.end());

  const double size = record.model_size > 0 ? record.model_size : 1.0;
  struct Hypothesis {
    Similarity t;
    std::size_t count, inversions;
    std::vector<std::size_t> nets;
  };
  std::vector<Hypothesis> found;
  std::size_t best_count = min_registration_inliers - 1;
  std::size_t tried = 0;
  for (const Seed& seed : seeds) {
    if (tried++ >= seed_primitives) break;
    const PrimitiveRecord& r = record.primitives[seed.primitive];
    for (std::size_t c = 0; c < seed.nets.size() && c < seed_candidates; ++c) {
      for (const auto& samples : suspect.samples[seed.nets[c]]) {
        auto t = fit_similarity(r.sample_poles, samples);
        if (!t || !(t->scale > 0) || !std::isfinite(t->scale)) continue;
        const double tol = registration_check_rel * size * t->scale;
        if (max_deviation(*t, r.sample_poles, samples) > tol) continue;
        Inliers pairs = inliers(record, suspect, index, *t, tol, out, used);
        if (pairs.cover.size() < min_registration_inliers) continue;
        // Refit on every inlier anchor (spread over the model: a far better lever than one net).
        auto refined = fit_similarity(pairs.cover, pairs.suspect);
        if (refined && refined->scale > 0) {
          Inliers again = inliers(record, suspect, index, *refined, match_tolerance_rel * size * refined->scale, out, used);
          if (again.cover.size() >= pairs.cover.size()) { t = refined; pairs = std::move(again); }
        }
        const std::size_t count = pairs.cover.size();
        if (count < best_count) continue;
        best_count = count;
        if (std::any_of(found.begin(), found.end(), [&](const Hypothesis& h) { return h.nets == pairs.nets; })) continue;
        found.push_back({*t, count, inversions(pairs.nets), std::move(pairs.nets)});
      }
    }
  }
  std::erase_if(found, [&](const Hypothesis& h) { return h.count < best_count; });
  std::stable_sort(found.begin(), found.end(),
                   [](const Hypothesis& a, const Hypothesis& b) { return a.inversions < b.inversions; });
  std::vector<Similarity> out_t;
  for (const Hypothesis& h : found) out_t.push_back(h.t);
  return out_t;
}

/// Registration rounds over the unmatched primitives of `record`: each round registers the
/// suspect (register_suspect), keeps the registrations under which the most primitives pair by
/// their sample poles, and pairs them. Round 0's equally good registrations are the caller's to
/// choose (`choice`, their number in `*choices`, the chosen one in `*registration`). Returns
/// whether round 0 registered the suspect.
bool registration_rounds(const CoverRecord& record, const SuspectNets& suspect, double tol, std::vector<bool>& used,
                         std::vector<std::optional<Match>>& out, std::size_t choice, std::size_t* choices,
                         std::optional<Similarity>* registration) {
  auto unmatched = [&] { return std::size_t(std::count(out.begin(), out.end(), std::nullopt)); };
  bool registered = false;
  for (int round = 0; round < registration_rounds_max && unmatched() >= min_registration_inliers; ++round) {
    std::vector<Similarity> candidates = register_suspect(record, suspect, used, out);
    if (candidates.empty()) break;
    // Anchors agree under every symmetry of a symmetric part, control nets not always: keep the
    // registrations under which the most primitives pair by their sample poles.
    if (candidates.size() > max_registration_candidates) candidates.resize(max_registration_candidates);
    std::vector<std::size_t> pairs(candidates.size());
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      std::vector<bool> trial_used = used;
      std::vector<std::optional<Match>> trial_out = out;
      pairs[c] = tolerant_pass(record, suspect, candidates[c].inverse(), tol, trial_used, trial_out);
    }
    const std::size_t most = *std::max_element(pairs.begin(), pairs.end());
    if (most == 0) break;
    std::vector<Similarity> best;
    for (std::size_t c = 0; c < candidates.size(); ++c)
      if (pairs[c] == most) best.push_back(candidates[c]);
    const std::size_t pick = round == 0 ? std::min(choice, best.size() - 1) : 0;
    if (round == 0 && choices != nullptr) *choices = best.size();
    if (round == 0 && registration != nullptr) *registration = best[pick];
    registered = true;
    tolerant_pass(record, suspect, best[pick].inverse(), tol, used, out);
  }
  return registered;
}

Point3 placed(const std::array<double, 12>& m, const Point3& x) {
  Point3 y{};
  for (std::size_t r = 0; r < 3; ++r) y[r] = m[4 * r] * x[0] + m[4 * r + 1] * x[1] + m[4 * r + 2] * x[2] + m[4 * r + 3];
  return y;
}

/// The suspect's nets once per location of their faces or edges, in the model's frame: a copy
/// moved by a similarity may keep its assembly structure (BRepBuilderAPI_Transform then changes
/// each instance's net by L⁻¹·T·L and keeps L) or bake it (IGES, or a writer that flattens).
struct SuspectOccurrences {
  StegoNets nets;  ///< handles repeated per location, anchors placed; surfaces first, as StegoNets
  std::vector<std::vector<std::vector<Point3>>> samples;
  std::vector<std::size_t> net;  ///< occurrence -> index into the suspect's nets
  std::vector<std::size_t> placement;  ///< occurrence -> index into that net's placements
};
SuspectOccurrences suspect_occurrences(const SuspectNets& suspect) {
  constexpr std::array<double, 12> identity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  const StegoNets& nets = suspect.nets;
  SuspectOccurrences o;
  for (std::size_t i = 0; i < suspect.size(); ++i) {
    const bool listed = i < nets.placements.size() && !nets.placements[i].empty();
    const std::vector<std::array<double, 12>> where = listed ? nets.placements[i] : std::vector{identity};
    for (std::size_t at = 0; at < where.size(); ++at) {
      const std::array<double, 12>& m = where[at];
      if (suspect.is_surface(i)) o.nets.surfaces.push_back(nets.surfaces[i]);
      else o.nets.curves.push_back(nets.curves[i - nets.surfaces.size()]);
      o.nets.anchors.push_back(placed(m, nets.anchors[i]));
      o.samples.emplace_back();
      for (const auto& set : suspect.samples[i]) {
        o.samples.back().emplace_back();
        for (const Point3& q : set) o.samples.back().back().push_back(placed(m, q));
      }
      o.net.push_back(i);
      o.placement.push_back(at);
    }
  }
  return o;
}

/// The unmatched primitives of an assembly's record once per occurrence, placed in the model's
/// frame (sample poles and anchor moved by the occurrence's location), with the primitive each
/// stands for. A suspect moved as a whole by T has occurrence i of a primitive at T · L_i.
struct Occurrences {
  CoverRecord record;
  std::vector<std::size_t> primitive;
  std::vector<std::size_t> instance;  ///< index into the primitive's instances
};
Occurrences occurrences_of(const CoverRecord& record, const std::vector<std::optional<Match>>& out) {
  Occurrences o;
  o.record.model_size = record.model_size;
  for (std::size_t p = 0; p < record.primitives.size(); ++p) {
    if (out[p]) continue;
    for (std::size_t at = 0; at < record.primitives[p].instances.size(); ++at) {
      const auto& m = record.primitives[p].instances[at];
      PrimitiveRecord r = record.primitives[p];
      r.instances.clear();
      for (Point3& q : r.sample_poles) q = placed(m, q);
      r.anchor = placed(m, r.anchor);
      o.record.primitives.push_back(std::move(r));
      o.primitive.push_back(p);
      o.instance.push_back(at);
    }
  }
  return o;
}

}  // namespace

Similarity similarity_of(const std::array<double, 12>& m) {
  Similarity t;
  t.scale = std::hypot(m[0], m[4], m[8]);
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 3; ++c) t.rotation[r][c] = m[4 * r + c] / t.scale;
    t.shift[r] = m[4 * r + 3];
  }
  return t;
}

Similarity compose(const Similarity& a, const Similarity& b) {
  Similarity t;
  t.scale = a.scale * b.scale;
  for (std::size_t r = 0; r < 3; ++r)
    for (std::size_t c = 0; c < 3; ++c)
      t.rotation[r][c] = a.rotation[r][0] * b.rotation[0][c] + a.rotation[r][1] * b.rotation[1][c] +
                         a.rotation[r][2] * b.rotation[2][c];
  t.shift = a.apply(b.shift);
  return t;
}

bool same_structure(const PrimitiveRecord& r, const StegoNets& nets, std::size_t index) {
  if (r.kind == PrimitiveKind::curve) {
    if (index < nets.surfaces.size()) return false;
    const auto& c = nets.curves[index - nets.surfaces.size()];
    return c->Degree() == r.u.degree && std::size_t(c->NbPoles()) == r.u.pole_count();
  }
  if (index >= nets.surfaces.size()) return false;
  const auto& s = nets.surfaces[index];
  const PoleCounts sn = distinct_pole_counts(*s), rn = distinct_pole_counts(r);
  const std::pair<int, std::size_t> a{s->UDegree(), sn.u}, b{s->VDegree(), sn.v};
  const std::pair<int, std::size_t> ra{r.u.degree, rn.u}, rb{r.v.degree, rn.v};
  return (a == ra && b == rb) || (a == rb && b == ra);
}

std::vector<std::optional<Match>> match(const CoverRecord& record, const StegoNets& nets, std::size_t choice,
                                        std::size_t* choices, std::optional<Similarity>* registration,
                                        std::vector<InstancePair>* instances) {
  if (choices != nullptr) *choices = 1;
  if (instances != nullptr) instances->clear();
  if (registration != nullptr) registration->reset();
  const std::size_t n = nets.surfaces.size() + nets.curves.size();
  std::vector<NetPrint> prints(n);
  std::multimap<Fingerprint, std::size_t> by_print;
  for (std::size_t i = 0; i < n; ++i) {
    prints[i] = i < nets.surfaces.size() ? print_surface(*nets.surfaces[i], record.model_size)
                                         : print_curve(*nets.curves[i - nets.surfaces.size()], record.model_size);
    by_print.emplace(prints[i].fingerprint, i);
  }
  std::vector<bool> used(n, false);
  std::vector<std::optional<Match>> out(record.primitives.size());
  // Exact fingerprints first, for all primitives, so that the fallback cannot steal a net.
  for (std::size_t p = 0; p < record.primitives.size(); ++p) {
    // Identical nets (several candidates): the nearest anchor decides.
    auto [lo, hi] = by_print.equal_range(record.primitives[p].fingerprint);
    std::optional<std::size_t> best;
    double best_d = std::numeric_limits<double>::infinity();
    for (auto it = lo; it != hi; ++it) {
      if (used[it->second]) continue;
      const double d = distance(nets.anchors[it->second], record.primitives[p].anchor);
      if (d < best_d) { best_d = d; best = it->second; }
    }
    if (best) {
      used[*best] = true;
      out[p] = Match{*best, prints[*best].orientations, true};
    }
  }
  if (std::count(out.begin(), out.end(), std::nullopt) == 0) return out;
  const SuspectNets suspect = suspect_of(nets);
  const double tol = match_tolerance_rel * (record.model_size > 0 ? record.model_size : 1.0);
  tolerant_pass(record, suspect, Similarity{}, tol, used, out, true);
  bool registered = false;
  // An assembly first in the model's frame: one registration of the whole model pairs every
  // instance of a shared primitive, and the instances are told apart by where they sit.
  if (std::any_of(record.primitives.begin(), record.primitives.end(),
                  [](const PrimitiveRecord& r) { return !r.instances.empty(); })) {
    const Occurrences world = occurrences_of(record, out);
    const SuspectOccurrences placed = suspect_occurrences(suspect);
    const SuspectNets world_suspect{placed.nets, placed.samples};
    std::vector<bool> world_used(placed.net.size());
    for (std::size_t w = 0; w < placed.net.size(); ++w) world_used[w] = used[placed.net[w]];
    std::vector<std::optional<Match>> world_out(world.record.primitives.size());
    tolerant_pass(world.record, world_suspect, Similarity{}, tol, world_used, world_out, true);  // baked in place (IGES)
    std::optional<Similarity> world_t;
    registered = registration_rounds(world.record, world_suspect, tol, world_used, world_out, choice, choices, &world_t);
    if (registration != nullptr) *registration = world_t;
    for (std::size_t w = 0; w < world_out.size(); ++w) {
      if (!world_out[w]) continue;
      Match m = std::move(*world_out[w]);
      const std::size_t occurrence = m.stego_index;
      m.stego_index = placed.net[occurrence];
      if (instances != nullptr)
        instances->push_back({world.primitive[w], world.instance[w], m.stego_index, placed.placement[occurrence],
                              m.stego_orientations});
      used[m.stego_index] = true;
      if (!out[world.primitive[w]]) out[world.primitive[w]] = std::move(m);
    }
  }
  // What is still unmatched (a part moved on its own, a record without instances): per part.
  registration_rounds(record, suspect, tol, used, out, registered ? 0 : choice, registered ? nullptr : choices,
                      registered ? nullptr : registration);
  return out;
}

Result<DirectionReading> read_direction(const PrimitiveRecord& cover, Direction dir, const StegoNets& nets,
                                        std::size_t index, std::uint8_t orientation, const OffsetCode& code) {
  DirectionReading r;
  r.where = match_direction(cover.kind, cover.orientation, orientation, dir);
  KnotVector stego;
  WeightGrid stego_weights;
  if (cover.kind == PrimitiveKind::surface) {
    if (index >= nets.surfaces.size()) return fail(Errc::invalid_argument, "read: kind mismatch");
    const auto& s = *nets.surfaces[index];
    stego = r.where.stego_dir == Direction::u ? u_knots(s) : v_knots(s);
    stego_weights = without_repeated(weights_of(s), repeated_rows(s));
  } else {
    if (index < nets.surfaces.size()) return fail(Errc::invalid_argument, "read: kind mismatch");
    const auto& c = *nets.curves[index - nets.surfaces.size()];
    stego = knots_of(c);
    stego_weights = weights_of(c);
  }
  r.stego_domain = stego.domain();
  if (r.where.reversed) stego = reversed(stego);
  const KnotVector& cover_dir = dir == Direction::v ? cover.v : cover.u;
  if (stego.degree != cover_dir.degree || stego.mults != cover_dir.mults)
    return fail(Errc::invalid_argument, "read: different knot structure");
  const WeightGrid layout = weights_in_cover_layout(stego_weights, cover.kind, cover.orientation, orientation);
  const WeightGrid cover_weights =
      cover.kind == PrimitiveKind::surface ? without_repeated(cover.weights, {cover.repeated_u, cover.repeated_v})
                                           : cover.weights;
  if (layout.rows != cover_weights.rows || layout.cols != cover_weights.cols)
    return fail(Errc::invalid_argument, "read: different pole grid");
  auto ratios = direction_ratios(cover_weights, layout, dir);
  if (!ratios) return fail(ratios.error().code, ratios.error().message);
  // The residual tolerance follows the precision the suspect's file carries (a file rounded to 8
  // digits cannot fit to 1e-9), capped well inside one bin of the code so that a reading that
  // passes still decides its symbol: beyond the cap the data cannot carry the mark.
  std::vector<double> carried(stego.knots);
  carried.insert(carried.end(), stego_weights.w.begin(), stego_weights.w.end());
  const double tolerance =
      std::min(fit_tolerance(stego, stego_weights.w, carried_digits(carried)), fit_tolerance_bin_fraction * code.bin_width());
  auto fit = fit_map(cover_dir, stego, *ratios, std::max(tolerance, default_fit_tolerance));
  if (!fit) return fail(fit.error().code, fit.error().message);
  r.fit = *fit;
  return r;
}

double stego_parameter(const DirectionReading& r, const KnotVector& cover_direction, double s) {
  const Interval c = cover_direction.domain();
  const double t = (s - c.lo) / c.length();
  return r.where.reversed ? r.stego_domain.hi - t * r.stego_domain.length()
                          : r.stego_domain.lo + t * r.stego_domain.length();
}

}  // namespace knotmark::brep
