// CoverRecord <-> CBOR through nlohmann::json: compact, self-describing, and doubles stay exact.
#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>

#include "knotmark/registry.h"

namespace knotmark {
namespace {

using nlohmann::json;

// Bumped when the layout changes; readers refuse versions they do not know. Format 2 adds the
// face prints ("faces"); a format 1 record still loads, without them (verify then has no
// per-face verdicts). Format 3 adds, per unmarked net, its structure, sample poles and anchor
// ("nets", aligned with "unmarked"), and per face the values behind its parameter hash; format
// 1 and 2 records still load without them (verify then compares those nets exactly). Format 4
// adds the mark's settings ("settings"); older records were all made with the default settings.
constexpr int record_format = 4;
constexpr int oldest_readable_format = 1;

json to_json(const KnotVector& k) { return {{"p", k.degree}, {"k", k.knots}, {"m", k.mults}}; }

KnotVector knots_from(const json& j) {
  return {j.at("p").get<int>(), j.at("k").get<std::vector<double>>(), j.at("m").get<std::vector<int>>()};
}

// A face print as one positional array (registries hold many covers; keys would double its size):
// [kind, surface, net (bytes, B-spline only, else null), parameters, edges, vertices,
//  vertex moments, instances, entity, primitive (or null)], then (format 3, only when there are
// any) the parameter values.
json to_json(const FacePrint& f) {
  const bool has_net = f.kind == SurfaceKind::bspline;
  json out = json::array({static_cast<int>(f.kind), f.surface,
                          has_net ? json::binary(std::vector<std::uint8_t>(f.net.begin(), f.net.end())) : json(nullptr),
                          f.parameters, f.edges, f.vertices, f.vertex_moments, f.instances, f.entity,
                          f.primitive ? json(*f.primitive) : json(nullptr)});
  if (!f.parameter_values.empty()) out.push_back(f.parameter_values);
  return out;
}

// An unmarked net's matching data as [kind, structure, sample poles, anchor].
json to_json(const NetRecord& n) {
  json poles = json::array();
  for (const auto& pole : n.sample_poles) poles.push_back({pole[0], pole[1], pole[2]});
  return json::array({static_cast<int>(n.kind), n.structure, poles, {n.anchor[0], n.anchor[1], n.anchor[2]}});
}

void read_net_details(const json& j, NetRecord& n) {
  const int kind = j.at(0).get<int>();
  if (kind != static_cast<int>(PrimitiveKind::surface) && kind != static_cast<int>(PrimitiveKind::curve))
    throw std::out_of_range("unknown net kind");
  n.kind = static_cast<PrimitiveKind>(kind);
  n.structure = j.at(1).get<std::array<std::uint32_t, 4>>();
  for (const json& pole : j.at(2)) n.sample_poles.push_back(pole.get<std::array<double, 3>>());
  n.anchor = j.at(3).get<std::array<double, 3>>();
}

FacePrint face_from(const json& j) {
  FacePrint f;
  const int kind = j.at(0).get<int>();
  if (kind < 0 || kind > static_cast<int>(SurfaceKind::other)) throw std::out_of_range("unknown surface kind");
  f.kind = static_cast<SurfaceKind>(kind);
  f.surface = j.at(1).get<std::vector<std::int64_t>>();
  if (!j.at(2).is_null()) {
    const auto& net = j.at(2).get_binary();
    if (net.size() != f.net.size()) throw std::out_of_range("bad face net fingerprint");
    std::copy(net.begin(), net.end(), f.net.begin());
  }
  f.parameters = j.at(3).get<std::uint64_t>();
  f.edges = j.at(4).get<std::uint32_t>();
  f.vertices = j.at(5).get<std::uint32_t>();
  f.vertex_moments = j.at(6).get<std::array<std::int64_t, 4>>();
  f.instances = j.at(7).get<std::uint32_t>();
  f.entity = j.at(8).get<std::uint64_t>();
  if (!j.at(9).is_null()) f.primitive = j.at(9).get<std::uint32_t>();
  if (j.size() > 10) f.parameter_values = j.at(10).get<std::vector<std::int64_t>>();
  return f;
}

// The settings as [bits, offset min, offset max, MAC bits, minimum redundancy].
json to_json(const MarkSettings& s) { return json::array({s.bits, s.min_rel, s.max_rel, s.mac_bits, s.min_redundancy}); }

MarkSettings settings_from(const json& j) {
  MarkSettings s{j.at(0).get<int>(), j.at(1).get<double>(), j.at(2).get<double>(), j.at(3).get<int>(),
                 j.at(4).get<double>()};
  if (!validate(s)) throw std::out_of_range("invalid settings");
  return s;
}

}  // namespace

std::vector<std::uint8_t> serialize(const CoverRecord& record) {
  json primitives = json::array();
  for (const PrimitiveRecord& p : record.primitives) {
    json poles = json::array();
    for (const auto& pole : p.sample_poles) poles.push_back({pole[0], pole[1], pole[2]});
    json primitive = {{"f", json::binary(std::vector<std::uint8_t>(p.fingerprint.begin(), p.fingerprint.end()))},
                     {"t", static_cast<int>(p.kind)},
                     {"o", p.orientation},
                     {"u", to_json(p.u)},
                     {"v", to_json(p.v)},
                     {"wr", p.weights.rows},
                     {"wc", p.weights.cols},
                     {"w", p.weights.w},
                     {"s", poles},
                     // Optional (records written before them read as zero / false): the anchor
                     // tells identical nets apart and registers a moved suspect; the repeated
                     // rows set the pole counts a re-read net is compared with.
                     {"a", {p.anchor[0], p.anchor[1], p.anchor[2]}},
                     {"ru", p.repeated_u},
                     {"rv", p.repeated_v}};
    // Optional, only for an assembly (no format change: older readers ignore it, older records
    // read as a single part): the locations of the primitive's occurrences.
    if (!p.instances.empty()) primitive["l"] = p.instances;
    primitives.push_back(std::move(primitive));
  }
  json slots = json::array();
  for (const SlotRecord& s : record.slots) slots.push_back({static_cast<int>(s.kind), s.primitive});
  json unmarked = json::array(), nets = json::array();
  for (const NetRecord& n : record.unmarked_nets) {
    unmarked.push_back(json::binary(std::vector<std::uint8_t>(n.fingerprint.begin(), n.fingerprint.end())));
    nets.push_back(to_json(n));
  }
  json doc = {{"format", record_format}, {"size", record.model_size}, {"primitives", primitives},
              {"slots", slots},          {"unmarked", unmarked},     {"nets", nets},
              {"settings", to_json(record.settings)}};
  if (record.faces) {
    json faces = json::array();
    for (const FacePrint& f : *record.faces) faces.push_back(to_json(f));
    doc["faces"] = std::move(faces);
  }
  return json::to_cbor(doc);
}

Result<CoverRecord> deserialize_record(std::span<const std::uint8_t> bytes) {
  try {
    const json doc = json::from_cbor(bytes.begin(), bytes.end());
    const int format = doc.at("format").get<int>();
    if (format < oldest_readable_format || format > record_format)
      return fail(Errc::parse_error, "cover record: unknown format version " + std::to_string(format));
    CoverRecord record;
    record.model_size = doc.at("size").get<double>();
    for (const json& j : doc.at("primitives")) {
      PrimitiveRecord p;
      const auto& f = j.at("f").get_binary();
      if (f.size() != p.fingerprint.size()) return fail(Errc::parse_error, "cover record: bad fingerprint");
      std::copy(f.begin(), f.end(), p.fingerprint.begin());
      p.kind = static_cast<PrimitiveKind>(j.at("t").get<int>());
      p.orientation = j.at("o").get<std::uint8_t>();
      p.u = knots_from(j.at("u"));
      p.v = knots_from(j.at("v"));
      p.weights = {j.at("wr").get<std::size_t>(), j.at("wc").get<std::size_t>(),
                   j.at("w").get<std::vector<double>>()};
      for (const json& pole : j.at("s")) p.sample_poles.push_back(pole.get<std::array<double, 3>>());
      if (j.contains("a")) p.anchor = j.at("a").get<std::array<double, 3>>();
      if (j.contains("ru")) p.repeated_u = j.at("ru").get<bool>();
      if (j.contains("rv")) p.repeated_v = j.at("rv").get<bool>();
      if (j.contains("l")) p.instances = j.at("l").get<std::vector<std::array<double, 12>>>();
      record.primitives.push_back(std::move(p));
    }
    for (const json& u : doc.at("unmarked")) {
      const auto& f = u.get_binary();
      if (f.size() != Fingerprint{}.size()) return fail(Errc::parse_error, "cover record: bad fingerprint");
      NetRecord net;
      std::copy(f.begin(), f.end(), net.fingerprint.begin());
      record.unmarked_nets.push_back(net);
    }
    if (format >= 3 && doc.contains("nets")) {
      const json& nets = doc.at("nets");
      if (nets.size() != record.unmarked_nets.size()) return fail(Errc::parse_error, "cover record: nets and unmarked differ in length");
      for (std::size_t i = 0; i < nets.size(); ++i) read_net_details(nets.at(i), record.unmarked_nets[i]);
    }
    for (const json& s : doc.at("slots")) {
      const auto primitive = s.at(1).get<std::size_t>();
      if (primitive >= record.primitives.size())
        return fail(Errc::parse_error, "cover record: slot names a missing primitive");
      record.slots.push_back({static_cast<SlotKind>(s.at(0).get<int>()), primitive});
    }
    if (format >= 2 && doc.contains("faces")) {
      std::vector<FacePrint> faces;
      for (const json& f : doc.at("faces")) {
        faces.push_back(face_from(f));
        if (faces.back().primitive && *faces.back().primitive >= record.primitives.size())
          return fail(Errc::parse_error, "cover record: face names a missing primitive");
      }
      record.faces = std::move(faces);
    }
    if (format >= 4) record.settings = settings_from(doc.at("settings"));
    return record;
  } catch (const json::exception& e) {
    return fail(Errc::parse_error, std::string("cover record: ") + e.what());
  } catch (const std::out_of_range& e) {
    return fail(Errc::parse_error, std::string("cover record: ") + e.what());
  }
}

}  // namespace knotmark
