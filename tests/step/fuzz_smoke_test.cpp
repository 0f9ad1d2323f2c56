// Smoke mode of the fuzz target, built with the normal compiler: a few thousand mutated inputs
// (seeded, the seed printed; KNOTMARK_FUZZ_SEED repeats a run) through fuzz_check. The long run
// with libFuzzer and sanitizers is tests/step/fuzz/run_fuzz.sh.

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "fuzz/fuzz_one.h"
#include "step/part21.h"
#include "step_test_support.h"
#include "support/seed.h"

namespace knotmark::step {
namespace {

constexpr int mutated_inputs = 3000;

std::vector<std::string> generated_inputs() {
  using test::make_file;
  return {
      make_file("#1=CARTESIAN_POINT('',(0.,1.E-05,-3.680416821911E-02));\n#2=DIRECTION('',(0.,0.,1.));"),
      make_file("#10=B_SPLINE_SURFACE_WITH_KNOTS('s',2,1,((#1,#2),(#3,#4),(#5,#6)),.UNSPECIFIED.,.F.,.F.,.F.,"
                "(3,3),(2,2),(0.,1.),(0.,2.5),.PIECEWISE_BEZIER_KNOTS.);"),
      make_file("#11 = ( BOUNDED_SURFACE() B_SPLINE_SURFACE(1,1,((#1,#2),(#3,#4)),.UNSPECIFIED.,.F.,.F.,.F.)\n"
                "B_SPLINE_SURFACE_WITH_KNOTS((2,2),(2,2),(0.,1.),(0.,1.),.UNSPECIFIED.) GEOMETRIC_REPRESENTATION_ITEM()\n"
                "RATIONAL_B_SPLINE_SURFACE(((1.,0.5),(0.7,1.))) REPRESENTATION_ITEM('') SURFACE() );",
                "\r\n"),
      make_file("#12=B_SPLINE_CURVE_WITH_KNOTS('c;#',3,(#1,#2,#3,#4,#5),.UNSPECIFIED.,.F.,.F.,(4,1,4),"
                "(-15.8,-14.,-13.7),.QUASI_UNIFORM_KNOTS.);\n"
                "#13=( BOUNDED_CURVE() B_SPLINE_CURVE(1,(#1,#2),.UNSPECIFIED.,.F.,.F.) "
                "B_SPLINE_CURVE_WITH_KNOTS((2,2),(0.,1.),.UNSPECIFIED.) CURVE() GEOMETRIC_REPRESENTATION_ITEM() "
                "REPRESENTATION_ITEM('') );"),
      make_file("#20=PCURVE('',#10,#21);\n#21=DEFINITIONAL_REPRESENTATION('',(#22),#23);\n#22=LINE('',#24,#25);\n"
                "#30=X('it''s',LENGTH_MEASURE(1.),$,*,\"0FF\",(),((1,2),(3)),'\\X2\\00E9\\X0\\');"),
  };
}

/// A header plus a window of consecutive instances around a B-spline entity of a corpus file.
std::vector<std::string> corpus_snippets(std::mt19937& rng, int count) {
  std::vector<std::string> out;
  const auto files = test::corpus_files();
  if (files.empty()) return out;
  for (int i = 0; i < count; ++i) {
    auto f = scan_file(files[rng() % files.size()]);
    if (!f) continue;
    const auto& inst = f->instances();
    std::vector<std::size_t> splines;
    for (std::size_t k = 0; k < inst.size(); ++k)
      if (f->text(inst[k]).find("B_SPLINE") != std::string_view::npos) splines.push_back(k);
    if (splines.empty()) continue;
    const std::size_t first = splines[rng() % splines.size()];
    std::string text = f->bytes().substr(0, f->data_sections()[0].text.begin) + "DATA;\n";
    for (std::size_t k = first; k < std::min(inst.size(), first + 8); ++k) text += std::string(f->text(inst[k])) + "\n";
    out.push_back(text + "ENDSEC;\nEND-ISO-10303-21;\n");
  }
  return out;
}

std::string mutate(std::string s, std::mt19937& rng) {
  static const std::string special = "'();#,.$*/\\\"=E-+0123456789 \n";
  const int steps = 1 + static_cast<int>(rng() % 4);
  for (int i = 0; i < steps && !s.empty(); ++i) {
    const std::size_t at = rng() % s.size();
    switch (rng() % 6) {
      case 0: s[at] = static_cast<char>(rng() & 0xFF); break;
      case 1: s.insert(at, 1, special[rng() % special.size()]); break;
      case 2: s.erase(at, 1 + rng() % 16); break;
      case 3: s.insert(at, s.substr(rng() % s.size(), 1 + rng() % 64)); break;
      case 4: s.resize(at); break;
      default: s[at] = special[rng() % special.size()]; break;
    }
  }
  return s;
}

TEST(FuzzSmoke, UnmutatedInputsPassTheWholeRoundTrip) {
  std::mt19937 rng(1);
  auto inputs = generated_inputs();
  for (auto& s : corpus_snippets(rng, 40)) inputs.push_back(std::move(s));
  for (const auto& s : inputs) {
    ASSERT_TRUE(scan(s)) << scan(s).error().message << "\n" << s;
    EXPECT_EQ(fuzz_check(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), "") << s;
  }
}

TEST(FuzzSmoke, MutatedInputsNeverBreakAnInvariant) {
  const auto seed = static_cast<unsigned>(test_support::seed_or_environment(std::random_device{}()));
  std::printf("FuzzSmoke seed %u (set KNOTMARK_SEED to repeat)\n", seed);
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  auto inputs = generated_inputs();
  for (auto& s : corpus_snippets(rng, 40)) inputs.push_back(std::move(s));
  int scanned = 0;
  for (int i = 0; i < mutated_inputs; ++i) {
    const std::string s = mutate(inputs[rng() % inputs.size()], rng);
    scanned += scan(s).has_value();
    const std::string problem = fuzz_check(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
    ASSERT_EQ(problem, "") << "input " << i << ":\n" << s;
  }
  std::printf("FuzzSmoke: %d of %d mutated inputs still scanned\n", scanned, mutated_inputs);
  EXPECT_GT(scanned, 0);
  EXPECT_LT(scanned, mutated_inputs);
}

}  // namespace
}  // namespace knotmark::step
