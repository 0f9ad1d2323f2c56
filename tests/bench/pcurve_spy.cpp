// How many of a file's pcurves OCCT's STEP reader throws away and projects anew: an LD_PRELOAD
// library that wraps ShapeFix_Edge::FixSameParameter and FixAddPCurve, the two calls of
// XSAlgo_AlgoContainer::CheckPCurve (OCCT 7.6: it tries the file's pcurve on a temporary edge and
// projects a new one when that needs a tolerance above twice the reader's precision), and prints
// the counts when the process ends (docs/PERFORMANCE.md, "The marked file's pcurves").
//
//   LD_PRELOAD=build/tests/bench/libknotmark-pcurve-spy.so build/tests/bench/knotmark-baseline-read FILE
//
// Written by hand because no tool reports it: the reader keeps no record of which pcurves it
// replaced. The symbols are the mangled names of the two member functions; a call between
// OCCT's own libraries goes through the PLT, so the preloaded definition takes it.

#include <dlfcn.h>

#include <cstdio>

#include <BRep_Tool.hxx>
#include <ShapeFix_Edge.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>

namespace {

struct Counts {
  int tried = 0;      // FixSameParameter on a file's pcurve
  int poor = 0;       // ... that needed a tolerance above 2e-7 (twice OCCT's default precision)
  int projected = 0;  // FixSameParameter right after FixAddPCurve: a projection was made
  bool after_projection = false;
  ~Counts() {
    std::fprintf(stderr, "pcurve-spy: %d file pcurves tried, %d needed a tolerance above 2e-7, %d projections\n",
                 tried, poor, projected);
  }
} counts;

template <class F>
F next(const char* symbol) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, symbol));
}

}  // namespace

extern "C" {

Standard_Boolean _ZN13ShapeFix_Edge12FixAddPCurveERK11TopoDS_EdgeRK11TopoDS_Facebd(ShapeFix_Edge* self,
                                                                                   const TopoDS_Edge& edge,
                                                                                   const TopoDS_Face& face, bool seam,
                                                                                   double precision) {
  using Fn = Standard_Boolean (*)(ShapeFix_Edge*, const TopoDS_Edge&, const TopoDS_Face&, bool, double);
  static const Fn real = next<Fn>("_ZN13ShapeFix_Edge12FixAddPCurveERK11TopoDS_EdgeRK11TopoDS_Facebd");
  counts.after_projection = true;
  return real(self, edge, face, seam, precision);
}

Standard_Boolean _ZN13ShapeFix_Edge16FixSameParameterERK11TopoDS_Edged(ShapeFix_Edge* self, const TopoDS_Edge& edge,
                                                                       double tolerance) {
  using Fn = Standard_Boolean (*)(ShapeFix_Edge*, const TopoDS_Edge&, double);
  static const Fn real = next<Fn>("_ZN13ShapeFix_Edge16FixSameParameterERK11TopoDS_Edged");
  const Standard_Boolean done = real(self, edge, tolerance);
  if (counts.after_projection) {
    ++counts.projected;
  } else {
    ++counts.tried;
    counts.poor += BRep_Tool::Tolerance(edge) > 2e-7;
  }
  counts.after_projection = false;
  return done;
}

}  // extern "C"
