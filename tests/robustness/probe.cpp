// Diagnostic (issue 7): which cover primitives a suspect lacks, and what the suspect holds near them.
// knotmark-probe COVER SUSPECT
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "brep/model.h"
#include "step/occt_reader.h"

using namespace knotmark;

namespace {
std::string structure(const PrimitiveRecord& r) {
  char b[160];
  if (r.kind == PrimitiveKind::curve)
    std::snprintf(b, sizeof b, "curve d%d n%zu k%zu", r.u.degree, r.u.pole_count(), r.u.knots.size());
  else
    std::snprintf(b, sizeof b, "surf d%d,%d n%zu,%zu k%zu,%zu rep%d%d", r.u.degree, r.v.degree, r.u.pole_count(),
                  r.v.pole_count(), r.u.knots.size(), r.v.knots.size(), r.repeated_u, r.repeated_v);
  return b;
}
std::string structure(const brep::StegoNets& n, std::size_t i) {
  char b[160];
  if (i < n.surfaces.size()) {
    const auto& s = n.surfaces[i];
    std::snprintf(b, sizeof b, "surf d%d,%d n%d,%d k%d,%d", s->UDegree(), s->VDegree(), s->NbUPoles(), s->NbVPoles(),
                  s->NbUKnots(), s->NbVKnots());
  } else {
    const auto& c = n.curves[i - n.surfaces.size()];
    std::snprintf(b, sizeof b, "curve d%d n%d k%d", c->Degree(), c->NbPoles(), c->NbKnots());
  }
  return b;
}
brep::Point3 placed(const std::array<double, 12>& m, const brep::Point3& x) {
  brep::Point3 y{};
  for (std::size_t r = 0; r < 3; ++r) y[r] = m[4 * r] * x[0] + m[4 * r + 1] * x[1] + m[4 * r + 2] * x[2] + m[4 * r + 3];
  return y;
}
double dist(const brep::Point3& a, const brep::Point3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) return 1;
  auto cover = step::read_step(argv[1]);
  auto suspect = step::read_step(argv[2]);
  if (!cover || !suspect) return 2;
  auto model = brep::discover(cover->shape);
  if (!model) return 3;
  const CoverRecord& record = model->survey.record;
  const brep::StegoNets nets = brep::all_nets(suspect->shape);
  const auto m = brep::match(record, nets);
  std::printf("cover primitives %zu, suspect surfaces %zu curves %zu, size %g\n", record.primitives.size(),
              nets.surfaces.size(), nets.curves.size(), record.model_size);
  const brep::StegoNets cnets = brep::all_nets(cover->shape);
  std::printf("cover all nets: surfaces %zu curves %zu\n", cnets.surfaces.size(), cnets.curves.size());
  std::map<std::string, int> hs, hc;
  for (std::size_t i = 0; i < cnets.anchors.size(); ++i) hc[structure(cnets, i)]++;
  for (std::size_t i = 0; i < nets.anchors.size(); ++i) hs[structure(nets, i)]++;
  std::map<std::string, std::pair<int, int>> both;
  for (auto& [k, v] : hc) both[k].first = v;
  for (auto& [k, v] : hs) both[k].second = v;
  for (auto& [k, v] : both) if (v.first != v.second) std::printf("  struct %-40s cover %d suspect %d\n", k.c_str(), v.first, v.second);
  for (std::size_t p = 0; p < record.primitives.size(); ++p) {
    const PrimitiveRecord& r = record.primitives[p];
    std::printf("prim %zu %s inst %zu faces/edges %zu: %s", p, structure(r).c_str(), r.instances.size(),
                r.kind == PrimitiveKind::surface ? model->primitives[p].faces.size() : model->primitives[p].edges.size(),
                m[p] ? (m[p]->by_fingerprint ? "fingerprint" : "tolerant") : "MISSING");
    if (m[p]) std::printf(" -> %zu %s", m[p]->stego_index, structure(nets, m[p]->stego_index).c_str());
    std::printf("\n");
    if (m[p]) continue;
    // nearest suspect anchors (model frame: cover occurrence 0 placed, suspect placed)
    const brep::Point3 a = r.instances.empty() ? r.anchor : placed(r.instances[0], r.anchor);
    std::vector<std::pair<double, std::size_t>> near;
    for (std::size_t i = 0; i < nets.anchors.size(); ++i) {
      const auto& pl = nets.placements[i];
      double d = 1e300;
      if (pl.empty()) d = dist(nets.anchors[i], a);
      for (const auto& q : pl) d = std::min(d, dist(placed(q, nets.anchors[i]), a));
      near.push_back({d, i});
    }
    std::sort(near.begin(), near.end());
    for (std::size_t k = 0; k < 3 && k < near.size(); ++k)
      std::printf("    near %zu d=%.3g %s plc %zu same_struct %d\n", near[k].second, near[k].first,
                  structure(nets, near[k].second).c_str(), nets.placements[near[k].second].size(),
                  int(brep::same_structure(r, nets, near[k].second)));
    std::printf("    knots u:");
    for (std::size_t k = 0; k < r.u.knots.size(); ++k) std::printf(" %.6g^%d", r.u.knots[k], r.u.mults[k]);
    if (r.kind == PrimitiveKind::surface) {
      std::printf(" | v:");
      for (std::size_t k = 0; k < r.v.knots.size(); ++k) std::printf(" %.6g^%d", r.v.knots[k], r.v.mults[k]);
    }
    std::printf("\n");
  }
}
