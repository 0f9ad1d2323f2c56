#include "step/bspline_entity.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <random>

#include "step/splice.h"
#include "step_test_support.h"

namespace knotmark::step {
namespace {

using test::make_file;
using test::scanned;

const std::string simple_surface =
    "#10 = B_SPLINE_SURFACE_WITH_KNOTS('face 1',2,1,(\n  (#1,#2),\n  (#3,#4),\n  (#5,#6)),\n"
    "  .UNSPECIFIED.,.F.,.F.,.F.,(3,3),(2,2),(-15.8,-13.7),(0.,2.5),.PIECEWISE_BEZIER_KNOTS.);";
const std::string rational_surface =
    "#11 = ( BOUNDED_SURFACE() B_SPLINE_SURFACE(1,1,((#1,#2),(#3,#4)),.UNSPECIFIED.,.F.,.T.,.F.)\n"
    "B_SPLINE_SURFACE_WITH_KNOTS((2,2),(2,2),(0.,1.),(0.,1.),.UNSPECIFIED.) GEOMETRIC_REPRESENTATION_ITEM()\n"
    "RATIONAL_B_SPLINE_SURFACE(((1.,0.5),(0.7,1.))) REPRESENTATION_ITEM('') SURFACE() );";
const std::string simple_curve =
    "#12 = B_SPLINE_CURVE_WITH_KNOTS('',3,(#1,#2,#3,#4,#5),.UNSPECIFIED.,.F.,.F.,(4,1,4),(0.,0.5,1.),\n"
    "  .QUASI_UNIFORM_KNOTS.);";
const std::string rational_curve =
    "#13 = ( BOUNDED_CURVE() B_SPLINE_CURVE(2,(#1,#2,#3),.CIRCULAR_ARC.,.F.,.F.) "
    "B_SPLINE_CURVE_WITH_KNOTS((3,3),(0.,1.),.PIECEWISE_BEZIER_KNOTS.) CURVE() "
    "GEOMETRIC_REPRESENTATION_ITEM() RATIONAL_B_SPLINE_CURVE((1.,0.70710678118654757,1.)) REPRESENTATION_ITEM('arc') );";
const std::string complex_nonrational_curve =
    "#14 = ( BOUNDED_CURVE() B_SPLINE_CURVE(1,(#1,#2),.UNSPECIFIED.,.F.,.F.) "
    "B_SPLINE_CURVE_WITH_KNOTS((2,2),(0.,1.),.UNSPECIFIED.) CURVE() GEOMETRIC_REPRESENTATION_ITEM() "
    "REPRESENTATION_ITEM('') );";
const std::string pcurve_data =
    "#20=PCURVE('',#10,#21);\n#21=DEFINITIONAL_REPRESENTATION('',(#22),#23);\n#22=LINE('',#24,#25);\n"
    "#24=CARTESIAN_POINT('',(0.25,-1.E-03));\n#25=VECTOR('',#26,1.);\n#26=DIRECTION('',(1.,0.));";

std::string all_entities() {
  std::string points;
  for (int i = 1; i <= 6; ++i) points += "#" + std::to_string(i) + "=CARTESIAN_POINT('',(" + std::to_string(i) + ".,0.,0.));\n";
  return points + simple_surface + "\n" + rational_surface + "\n" + simple_curve + "\n" + rational_curve + "\n" +
         complex_nonrational_curve + "\n" + pcurve_data;
}

/// New text is wrapped at 72 columns; compare values without the line breaks.
std::string without_blanks(std::string s) {
  s.erase(std::remove_if(s.begin(), s.end(), [](char c) { return c == ' ' || c == '\n' || c == '\r'; }), s.end());
  return s;
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

TEST(FormatReal, RoundTripsRandomDoublesBitExactly) {
  const auto seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::printf("FormatReal seed %u\n", seed);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 200000; ++i) {
    // Half random bit patterns (every exponent, subnormals), half knot-like values.
    double x = i % 2 ? std::bit_cast<double>(rng()) : unit(rng) * std::pow(10.0, static_cast<int>(rng() % 9) - 4);
    if (!std::isfinite(x)) continue;
    const std::string text = format_real(x);
    ASSERT_NE(text.find('.'), std::string::npos) << text;
    ASSERT_EQ(text.find('e'), std::string::npos) << text;
    double back = 0.0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), back);
    ASSERT_TRUE(ec == std::errc() && ptr == text.data() + text.size()) << text;
    ASSERT_TRUE(same_bits(back, x)) << text;
    ASSERT_TRUE(same_bits(std::strtod(text.c_str(), nullptr), x)) << text;
    // And it is a Part 21 REAL token, read back by our scanner's rules.
    ASSERT_TRUE(parse_real(text, back));
    ASSERT_TRUE(same_bits(back, x));
  }
}

TEST(FormatReal, ReadableExamples) {
  EXPECT_EQ(format_real(2.0), "2.");
  EXPECT_EQ(format_real(0.0), "0.");
  EXPECT_EQ(format_real(-0.0), "-0.");
  EXPECT_EQ(format_real(0.1), "0.10000000000000001");
  EXPECT_EQ(format_real(1e-5), "1.0000000000000001E-05");
  EXPECT_EQ(format_real(-15.8), "-15.800000000000001");
  EXPECT_EQ(format_real(1e300), "1.0000000000000001E+300");
}

TEST(BsplineView, SimpleSurface) {
  const auto f = scanned(make_file(all_entities()));
  auto v = view_bspline(f, 10);
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_EQ(v->kind, BsplineKind::surface);
  EXPECT_FALSE(v->rational);
  EXPECT_FALSE(v->complex);
  EXPECT_EQ(v->name, "'face 1'");
  EXPECT_EQ(v->u.degree, 2);
  EXPECT_EQ(v->v.degree, 1);
  ASSERT_EQ(v->u_count(), 3u);
  ASSERT_EQ(v->v_count(), 2u);
  EXPECT_EQ(v->control_points[2][1], 6u);
  EXPECT_EQ(v->form, "UNSPECIFIED");
  EXPECT_EQ(v->u_closed, "F");
  EXPECT_EQ(v->u.mults, (std::vector<int>{3, 3}));
  EXPECT_EQ(v->u.knots, (std::vector<double>{-15.8, -13.7}));
  EXPECT_EQ(v->v.knots, (std::vector<double>{0.0, 2.5}));
  EXPECT_EQ(v->knot_spec, "PIECEWISE_BEZIER_KNOTS");
  EXPECT_TRUE(v->weights.empty());
  EXPECT_TRUE(check_consistency(*v));
}

TEST(BsplineView, ComplexRationalSurfaceAndCurves) {
  const auto f = scanned(make_file(all_entities()));
  auto s = view_bspline(f, 11);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_TRUE(s->rational);
  EXPECT_TRUE(s->complex);
  EXPECT_EQ(s->v_closed, "T");
  ASSERT_EQ(s->weights.size(), 2u);
  EXPECT_EQ(s->weights[0][1], 0.5);
  EXPECT_EQ(s->weights[1][0], 0.7);
  EXPECT_TRUE(check_consistency(*s));
  auto c = view_bspline(f, 12);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->kind, BsplineKind::curve);
  EXPECT_EQ(c->u.degree, 3);
  EXPECT_EQ(c->control_points[0].size(), 5u);
  EXPECT_EQ(c->u.knots, (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_TRUE(check_consistency(*c));
  auto r = view_bspline(f, 13);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->rational);
  EXPECT_EQ(r->name, "'arc'");
  EXPECT_EQ(r->form, "CIRCULAR_ARC");
  EXPECT_EQ(r->weights[0][1], 0.70710678118654757);
  EXPECT_TRUE(check_consistency(*r));
  auto n = view_bspline(f, 14);
  ASSERT_TRUE(n) << n.error().message;
  EXPECT_FALSE(n->rational);
  EXPECT_TRUE(n->complex);
  auto not_one = view_bspline(f, 20);
  ASSERT_FALSE(not_one);
  EXPECT_EQ(not_one.error().message.rfind("not a B-spline entity", 0), 0u);
}

TEST(BsplineView, InconsistentCountsAreReported) {
  const auto f = scanned(make_file("#1=B_SPLINE_CURVE_WITH_KNOTS('',2,(#2,#3,#4),.UNSPECIFIED.,.F.,.F.,(3,2),(0.,1.),.UNSPECIFIED.);\n"
                                   "#5=B_SPLINE_CURVE_WITH_KNOTS('',1,(#2,#3),.UNSPECIFIED.,.F.,.F.,(2,2),(0.,1.,2.),.UNSPECIFIED.);\n"
                                   "#6=B_SPLINE_CURVE_WITH_KNOTS('',1,(#2,#3),.UNSPECIFIED.,.F.,.F.,(2,2),(1.,0.),.UNSPECIFIED.);\n"
                                   "#7=B_SPLINE_CURVE_WITH_KNOTS('',1,(#2,#3),.UNSPECIFIED.,.F.,(2,2),(1.,0.),.UNSPECIFIED.);"));
  auto sum = check_consistency(*view_bspline(f, 1));
  ASSERT_FALSE(sum);
  EXPECT_NE(sum.error().message.find("sum of multiplicities 5"), std::string::npos) << sum.error().message;
  auto count = check_consistency(*view_bspline(f, 5));
  ASSERT_FALSE(count);
  EXPECT_NE(count.error().message.find("3 knots but 2 multiplicities"), std::string::npos);
  EXPECT_FALSE(check_consistency(*view_bspline(f, 6)));
  auto short_params = view_bspline(f, 7);
  ASSERT_FALSE(short_params);
  EXPECT_NE(short_params.error().message.find("8 parameters, expected 9"), std::string::npos);
}

TEST(FormatBspline, NoEditGivesTheOriginalText) {
  const auto f = scanned(make_file(all_entities()));
  for (std::uint64_t id : {10u, 11u, 12u, 13u, 14u}) {
    auto v = view_bspline(f, id);
    ASSERT_TRUE(v);
    auto text = format_bspline(f, *v, {});
    ASSERT_TRUE(text) << text.error().message;
    EXPECT_EQ(*text, f.text(*f.find(id)));
    // Identical values given explicitly also keep the text.
    BsplineEdit same{v->u.knots, v->kind == BsplineKind::surface ? v->v.knots : std::vector<double>{}, v->weights};
    EXPECT_EQ(*format_bspline(f, *v, same), f.text(*f.find(id)));
  }
}

TEST(FormatBspline, RationalSurfaceGetsNewKnotsAndWeightsOnly) {
  const auto f = scanned(make_file(all_entities()));
  const auto v = *view_bspline(f, 11);
  const BsplineEdit edit{{0.0, 1.0}, {0.0, 1.25}, {{1.0, 0.5}, {0.7, 1.0 / 3.0}}};
  auto text = format_bspline(f, v, edit);
  ASSERT_TRUE(text) << text.error().message;
  EXPECT_NE(text->find("(0.,1.),(0.,1.25),.UNSPECIFIED.)"), std::string::npos) << *text;  // unchanged u text kept
  EXPECT_NE(text->find("0.33333333333333331"), std::string::npos) << *text;
  EXPECT_NE(without_blanks(*text).find("((1.,0.5),(0.69999999999999996,0.33333333333333331))"), std::string::npos) << *text;
  EXPECT_EQ(text->substr(0, 40), f.text(*f.find(11)).substr(0, 40));
  SpliceWriter w(f);
  ASSERT_TRUE(w.replace(11, *text));
  auto out = scan(*w.write());
  ASSERT_TRUE(out) << out.error().message;
  EXPECT_TRUE(expect_values(*out, 11, v, edit));
  const BsplineEdit other{{0.0, 1.0}, {0.0, 1.0}, {{1.0, 0.5}, {0.7, 0.25}}};
  EXPECT_FALSE(expect_values(*out, 11, v, other));
}

TEST(FormatBspline, NonRationalSimpleSurfaceBecomesTheComplexRationalEntity) {
  const auto f = scanned(make_file(all_entities()));
  const auto v = *view_bspline(f, 10);
  BsplineEdit edit;
  edit.u_knots = {-15.8, -13.6};
  edit.weights = {{1.0, 1.1}, {0.9, 1.2}, {1.0, 1.0}};
  auto text = format_bspline(f, v, edit);
  ASSERT_TRUE(text) << text.error().message;
  // OCCT's record order (also the standard's alphabetical one), the name in REPRESENTATION_ITEM.
  const std::vector<std::string> order = {"#10 = ( BOUNDED_SURFACE() B_SPLINE_SURFACE(", "B_SPLINE_SURFACE_WITH_KNOTS(",
                                          "GEOMETRIC_REPRESENTATION_ITEM()", "RATIONAL_B_SPLINE_SURFACE(",
                                          "REPRESENTATION_ITEM('face 1')", "SURFACE() );"};
  std::size_t at = 0;
  for (const auto& piece : order) {
    const auto found = text->find(piece, at);
    ASSERT_NE(found, std::string::npos) << piece << "\n" << *text;
    at = found + piece.size();
  }
  EXPECT_NE(text->find("(\n  (#1,#2),\n  (#3,#4),\n  (#5,#6))"), std::string::npos) << "control points copied as written";
  EXPECT_NE(text->find("(0.,2.5)"), std::string::npos) << "unchanged v knots copied as written";
  EXPECT_NE(text->find(".PIECEWISE_BEZIER_KNOTS."), std::string::npos) << "two distinct knots: the spec still holds";
  SpliceWriter w(f);
  ASSERT_TRUE(w.replace(10, *text));
  auto out = scan(*w.write());
  ASSERT_TRUE(out) << out.error().message;
  auto back = view_bspline(*out, 10);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_TRUE(back->rational);
  EXPECT_TRUE(back->complex);
  EXPECT_TRUE(expect_values(*out, 10, v, edit));
}

TEST(FormatBspline, KnotSpecBecomesUnspecifiedWhereItMayNoLongerHold) {
  const auto f = scanned(make_file(all_entities()));
  const auto c = *view_bspline(f, 12);  // QUASI_UNIFORM_KNOTS with three distinct knots
  auto moved = format_bspline(f, c, {{0.0, 0.6, 1.0}, {}, {}});
  ASSERT_TRUE(moved);
  EXPECT_NE(moved->find(".UNSPECIFIED.);"), std::string::npos) << *moved;
  EXPECT_EQ(moved->find("QUASI_UNIFORM"), std::string::npos) << *moved;
  // Weights only: the knots stay, and so does the spec; the curve becomes rational.
  auto weighted = format_bspline(f, c, {{}, {}, {{1.0, 2.0, 1.0, 1.0, 1.0}}});
  ASSERT_TRUE(weighted);
  EXPECT_NE(weighted->find(".QUASI_UNIFORM_KNOTS."), std::string::npos) << *weighted;
  EXPECT_NE(without_blanks(*weighted).find("RATIONAL_B_SPLINE_CURVE((1.,2.,1.,1.,1.))"), std::string::npos) << *weighted;
  // All weights 1 on a non-rational entity: nothing to write.
  EXPECT_EQ(*format_bspline(f, c, {{}, {}, {{1.0, 1.0, 1.0, 1.0, 1.0}}}), f.text(*f.find(12)));
}

TEST(FormatBspline, ComplexNonRationalCurveGetsTheRationalRecordInAlphabeticalPlace) {
  const auto f = scanned(make_file(all_entities()));
  const auto c = *view_bspline(f, 14);
  const BsplineEdit edit{{}, {}, {{1.0, 1.5}}};
  auto text = format_bspline(f, c, edit);
  ASSERT_TRUE(text) << text.error().message;
  EXPECT_NE(without_blanks(*text).find("GEOMETRIC_REPRESENTATION_ITEM()RATIONAL_B_SPLINE_CURVE((1.,1.5))REPRESENTATION_ITEM('')"),
            std::string::npos)
      << *text;
  SpliceWriter w(f);
  ASSERT_TRUE(w.replace(14, *text));
  auto out = scan(*w.write());
  ASSERT_TRUE(out);
  EXPECT_TRUE(expect_values(*out, 14, c, edit));
}

TEST(FormatBspline, RefusesBadEdits) {
  const auto f = scanned(make_file(all_entities()));
  const auto s = *view_bspline(f, 10);
  const auto code = [&](const BsplineEdit& e) {
    auto r = format_bspline(f, s, e);
    return r ? Errc::internal : r.error().code;
  };
  EXPECT_EQ(code({{0.0, 1.0, 2.0}, {}, {}}), Errc::invalid_argument);               // count
  EXPECT_EQ(code({{1.0, 0.0}, {}, {}}), Errc::invalid_argument);                    // order
  EXPECT_EQ(code({{0.0, NAN}, {}, {}}), Errc::invalid_argument);                    // finite
  EXPECT_EQ(code({{}, {}, {{1.0, 1.0}, {1.0, -1.0}, {1.0, 1.0}}}), Errc::invalid_argument);  // positive
  EXPECT_EQ(code({{}, {}, {{1.0, 1.0}, {1.0, 1.0}}}), Errc::invalid_argument);      // shape
}

TEST(GenericAccess, PcurveChainAndPoints) {
  const auto f = scanned(make_file(all_entities()));
  auto pcurve = parse_typed(f, 20, "PCURVE");
  ASSERT_TRUE(pcurve) << pcurve.error().message;
  const auto& a = pcurve->records[0].params;
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[1].ref, 10u);
  auto rep = parse_typed(f, a[2].ref, "DEFINITIONAL_REPRESENTATION");
  ASSERT_TRUE(rep);
  const auto item = rep->records[0].params[1].items[0].ref;
  auto line = parse_typed(f, item, "LINE");
  ASSERT_TRUE(line);
  auto origin = point_coordinates(f, line->records[0].params[1].ref);
  ASSERT_TRUE(origin);
  EXPECT_EQ(*origin, (std::vector<double>{0.25, -1e-3}));
  auto vec = parse_typed(f, line->records[0].params[2].ref, "VECTOR");
  ASSERT_TRUE(vec);
  EXPECT_EQ(vec->records[0].params[2].real, 1.0);
  EXPECT_EQ(*point_coordinates(f, vec->records[0].params[1].ref), (std::vector<double>{1.0, 0.0}));
  EXPECT_FALSE(parse_typed(f, 20, "LINE"));
  EXPECT_FALSE(point_coordinates(f, 20));
}

}  // namespace
}  // namespace knotmark::step
