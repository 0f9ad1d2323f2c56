#include "brep/nurbs_convert.h"

#include <Geom2dConvert.hxx>
#include <Geom2d_BezierCurve.hxx>
#include <Geom2d_Line.hxx>
#include <Geom2d_TrimmedCurve.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array1OfPnt2d.hxx>

#include <algorithm>
#include <cmath>

namespace knotmark::brep {
namespace {

/// A pcurve range end closer than this to the curve's own end is taken as that end (no Segment).
constexpr double same_end_tolerance = 1e-14;

}  // namespace

Nurbs to_nurbs(const Geom2d_BSplineCurve& c) {
  Nurbs n;
  n.dim = 2;
  n.knots.degree = c.Degree();
  for (int i = 1; i <= c.NbKnots(); ++i) {
    n.knots.knots.push_back(c.Knot(i));
    n.knots.mults.push_back(c.Multiplicity(i));
  }
  for (int i = 1; i <= c.NbPoles(); ++i) {
    n.poles.push_back(c.Pole(i).X());
    n.poles.push_back(c.Pole(i).Y());
    n.weights.push_back(c.IsRational() ? c.Weight(i) : 1.0);
  }
  return n;
}

Handle(Geom2d_BSplineCurve) to_geom2d(const Nurbs& n) {
  const int np = int(n.weights.size());
  TColgp_Array1OfPnt2d poles(1, np);
  TColStd_Array1OfReal weights(1, np);
  for (int i = 0; i < np; ++i) {
    poles.SetValue(i + 1, gp_Pnt2d(n.poles[std::size_t(2 * i)], n.poles[std::size_t(2 * i + 1)]));
    weights.SetValue(i + 1, n.weights[std::size_t(i)]);
  }
  const int nk = int(n.knots.knots.size());
  TColStd_Array1OfReal knots(1, nk);
  TColStd_Array1OfInteger mults(1, nk);
  for (int i = 0; i < nk; ++i) {
    knots.SetValue(i + 1, n.knots.knots[std::size_t(i)]);
    mults.SetValue(i + 1, n.knots.mults[std::size_t(i)]);
  }
  return new Geom2d_BSplineCurve(poles, weights, knots, mults, n.knots.degree);
}

Result<Nurbs> pcurve_to_nurbs(const Handle(Geom2d_Curve)& pcurve, double first, double last) {
  Handle(Geom2d_Curve) c = pcurve;
  while (auto t = Handle(Geom2d_TrimmedCurve)::DownCast(c)) c = t->BasisCurve();
  Handle(Geom2d_BSplineCurve) b;
  if (c->IsKind(STANDARD_TYPE(Geom2d_Line))) {
    // Geom2dConvert converts a line exactly and on the same parameter (not so circles and ellipses).
    b = Geom2dConvert::CurveToBSplineCurve(new Geom2d_TrimmedCurve(c, first, last));
  } else if (auto z = Handle(Geom2d_BezierCurve)::DownCast(c)) {
    b = Geom2dConvert::CurveToBSplineCurve(z);
  } else if (auto s = Handle(Geom2d_BSplineCurve)::DownCast(c)) {
    b = Handle(Geom2d_BSplineCurve)::DownCast(s->Copy());
  } else {
    return fail(Errc::invalid_argument, std::string("pcurve without exact B-spline form: ") + c->DynamicType()->Name());
  }
  if (b->IsPeriodic()) b->SetNotPeriodic();
  const bool clamped = b->Multiplicity(1) == b->Degree() + 1 && b->Multiplicity(b->NbKnots()) == b->Degree() + 1;
  const double tol = same_end_tolerance * std::max(1.0, std::abs(last - first));
  if (!clamped || first > b->FirstParameter() + tol || last < b->LastParameter() - tol) b->Segment(first, last);
  return to_nurbs(*b);
}

}  // namespace knotmark::brep
