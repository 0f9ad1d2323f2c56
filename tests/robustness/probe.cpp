// Diagnostic (issue 7): which cover primitives a suspect lacks, and what the suspect holds near them.
// knotmark-probe COVER SUSPECT
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <BRep_Tool.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Vertex.hxx>

#include "brep/compare_nets.h"
#include "brep/face_print.h"
#include "brep/model.h"
#include "knotmark/knotmark.h"
#include "step/occt_reader.h"
#include "step/suspect_access.h"
#include <Interface_Static.hxx>
#include <cstdlib>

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

int faces(const char* a, const char* b) {
  auto cover = step::read_step(a);
  auto suspect = step::read_step(b);
  if (!cover || !suspect) return 2;
  const double size = brep::model_size(cover->shape);
  const auto pc = brep::print_faces(cover->shape, size);
  std::optional<brep::Similarity> to_cover;
  if (std::getenv("REGISTER")) {
    auto model = brep::discover(cover->shape);
    if (!model) return 3;
    std::optional<brep::Similarity> reg;
    brep::match(model->survey.record, brep::all_nets(suspect->shape), 0, nullptr, &reg);
    if (reg) to_cover = reg->inverse();
    std::printf("registered: %d scale %g\n", int(bool(reg)), reg ? reg->scale : 1.0);
  }
  const auto ps = brep::print_faces(suspect->shape, size, to_cover);
  std::vector<FacePrint> c, s;
  for (const auto& f : pc) c.push_back(f.print);
  for (const auto& f : ps) s.push_back(f.print);
  const auto pairs = brep::match_faces(c, s);
  std::printf("size %g, faces %zu / %zu\n", size, c.size(), s.size());
  auto show = [](const char* who, const FacePrint& p) {
    std::printf("   %s kind %s edges %u vertices %u moments %lld %lld %lld %lld\n", who, to_string(p.kind), p.edges,
                p.vertices, (long long)p.vertex_moments[0], (long long)p.vertex_moments[1],
                (long long)p.vertex_moments[2], (long long)p.vertex_moments[3]);
  };
  for (const auto& pr : pairs) {
    if (pr.same) continue;
    std::printf("pair cover %lld suspect %lld: %s\n", pr.cover ? (long long)*pr.cover : -1LL,
                pr.suspect ? (long long)*pr.suspect : -1LL, pr.why.c_str());
    if (pr.cover) show("cover  ", c[*pr.cover]);
    if (pr.suspect) show("suspect", s[*pr.suspect]);
    if (pr.cover && pr.suspect) {
      for (const auto* f : {&pc[*pr.cover].face, &ps[*pr.suspect].face}) {
        TopTools_IndexedMapOfShape vs;
        TopExp::MapShapes(*f, TopAbs_VERTEX, vs);
        std::printf("     vertices:");
        for (int i = 1; i <= vs.Extent(); ++i) {
          const TopoDS_Vertex v = TopoDS::Vertex(vs(i));
          gp_Pnt q = BRep_Tool::Pnt(v);
          double tol = BRep_Tool::Tolerance(v);
          if (to_cover && f == &ps[*pr.suspect].face) {
            const auto m = to_cover->apply({q.X(), q.Y(), q.Z()});
            q = gp_Pnt(m[0], m[1], m[2]);
            tol *= to_cover->scale;
          }
          std::printf(" (%.9g %.9g %.9g tol %.2g)", q.X(), q.Y(), q.Z(), tol);
        }
        std::printf("\n");
      }
    }
  }
  return 0;
}

// verify COVER SUSPECT SCALE [MODE]: compare_geometry with the reader's precision values times SCALE
int verify_scaled(const char* a, const char* b, double scale, int mode) {
  if (!step::init_occt()) return 2;
  std::printf("read.precision.mode %d val %g, maxprecision.mode %d val %g\n", Interface_Static::IVal("read.precision.mode"),
              Interface_Static::RVal("read.precision.val"), Interface_Static::IVal("read.maxprecision.mode"),
              Interface_Static::RVal("read.maxprecision.val"));
  auto cover = read_cover(a);
  if (!cover) return 3;
  Interface_Static::SetRVal("read.maxprecision.val", Interface_Static::RVal("read.maxprecision.val") * scale);
  Interface_Static::SetRVal("read.precision.val", Interface_Static::RVal("read.precision.val") * scale);
  if (mode >= 0) Interface_Static::SetIVal("read.maxprecision.mode", mode);
  if (const char* v = std::getenv("PRECISION")) {  // user precision (mode 1), absolute
    Interface_Static::SetIVal("read.precision.mode", 1);
    Interface_Static::SetRVal("read.precision.val", std::atof(v));
  }
  std::printf("now read.precision.val %g, maxprecision.mode %d val %g\n", Interface_Static::RVal("read.precision.val"),
              Interface_Static::IVal("read.maxprecision.mode"), Interface_Static::RVal("read.maxprecision.val"));
  auto suspect = Suspect::read(b);
  if (!suspect) return 4;
  auto g = compare_geometry(*suspect, *cover);
  if (!g) return 5;
  std::printf("faces identical %zu reparam %zu modified %zu missing %zu added %zu; nets missing %zu added %zu\n",
              g->faces.identical, g->faces.reparameterized, g->faces.modified, g->faces.missing, g->faces.added, g->missing,
              g->added);
  for (const FaceComparison& f : g->face_list)
    if (f.verdict == FaceVerdict::modified || f.verdict == FaceVerdict::missing || f.verdict == FaceVerdict::added)
      std::printf("  %s face cover %lld suspect %lld (%s, #%llu/#%llu): %s\n", to_string(f.verdict),
                  f.cover_face ? (long long)*f.cover_face : -1LL, f.suspect_face ? (long long)*f.suspect_face : -1LL,
                  to_string(f.kind), (unsigned long long)f.cover_entity, (unsigned long long)f.suspect_entity, f.why.c_str());
  return 0;
}

// vmatch COVER SUSPECT: verify's matching (slotted primitives plus the unmarked nets of the record)
int vmatch(const char* a, const char* b) {
  auto cover = read_cover(a);
  auto suspect = step::read_step(b);
  if (!cover || !suspect) return 2;
  const CoverRecord all = brep::with_unmarked_nets(cover->record);
  const brep::StegoNets nets = brep::all_nets(suspect->shape);
  const auto m = brep::match(all, nets);
  std::vector<int> owner(nets.anchors.size(), -1);
  for (std::size_t k = 0; k < m.size(); ++k)
    if (m[k]) owner[m[k]->stego_index] = int(k);
  std::printf("record %zu slotted + %zu unmarked; nets %zu\n", cover->record.primitives.size(),
              cover->record.unmarked_nets.size(), nets.anchors.size());
  for (std::size_t k = 0; k < m.size(); ++k)
    if (!m[k] || !m[k]->by_fingerprint || std::getenv("ALL"))
      std::printf("prim %zu%s %s anchor %.9g %.9g %.9g: %s %lld\n", k, k >= cover->record.primitives.size() ? " (unmarked)" : "",
                  structure(all.primitives[k]).c_str(), all.primitives[k].anchor[0], all.primitives[k].anchor[1],
                  all.primitives[k].anchor[2], m[k] ? (m[k]->by_fingerprint ? "fingerprint" : "tolerant") : "UNMATCHED",
                  m[k] ? (long long)m[k]->stego_index : -1LL);
  for (std::size_t i = 0; i < nets.anchors.size(); ++i)
    if (owner[i] < 0)
      std::printf("net %zu %s unpaired, anchor %.9g %.9g %.9g\n", i, structure(nets, i).c_str(), nets.anchors[i][0],
                  nets.anchors[i][1], nets.anchors[i][2]);
  return 0;
}

int poles(const char* b, std::size_t i, std::size_t j) {
  auto suspect = step::read_step(b);
  if (!suspect) return 2;
  const brep::StegoNets nets = brep::all_nets(suspect->shape);
  double d = 0;
  if (i < nets.surfaces.size()) {
    const auto &x = nets.surfaces[i], &y = nets.surfaces[j];
    for (int u = 1; u <= x->NbUPoles(); ++u)
      for (int v = 1; v <= x->NbVPoles(); ++v) d = std::max(d, x->Pole(u, v).Distance(y->Pole(u, v)));
  } else {
    const auto &x = nets.curves[i - nets.surfaces.size()], &y = nets.curves[j - nets.surfaces.size()];
    for (int u = 1; u <= x->NbPoles(); ++u) d = std::max(d, x->Pole(u).Distance(y->Pole(u)));
  }
  std::printf("max pole distance %g (size %g)\n", d, brep::model_size(suspect->shape));
  return 0;
}

int main(int argc, char** argv) {
  if (argc == 5 && std::string(argv[1]) == "poles") return poles(argv[2], std::size_t(std::atol(argv[3])), std::size_t(std::atol(argv[4])));
  if (argc == 4 && std::string(argv[1]) == "vmatch") return vmatch(argv[2], argv[3]);
  if (argc >= 5 && std::string(argv[1]) == "verify")
    return verify_scaled(argv[2], argv[3], std::atof(argv[4]), argc > 5 ? std::atoi(argv[5]) : -1);
  if (argc == 4 && std::string(argv[1]) == "faces") return faces(argv[2], argv[3]);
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
    std::printf(" anchor %.9g %.9g %.9g", r.anchor[0], r.anchor[1], r.anchor[2]);
    if (m[p]) std::printf(" net anchor %.9g %.9g %.9g", nets.anchors[m[p]->stego_index][0], nets.anchors[m[p]->stego_index][1], nets.anchors[m[p]->stego_index][2]);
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
