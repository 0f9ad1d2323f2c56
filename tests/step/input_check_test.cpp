// check_input and scan_input: what OCCT's reader must never see is refused with the entity's #id,
// and what real files hold is accepted (every corpus file, as a cover).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <random>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "step/input_check.h"
#include "step/part21.h"
#include "step_test_support.h"
#include "support/seed.h"

namespace knotmark::step {
namespace {

using test::make_file;

/// A rational bicubic-by-linear patch, a curve on four poles and a vertex: valid as written.
std::string valid_data() {
  return "#1=CARTESIAN_POINT('',(0.,0.,0.));\n#2=CARTESIAN_POINT('',(0.,1.,0.));\n"
         "#3=CARTESIAN_POINT('',(1.,0.,0.));\n#4=CARTESIAN_POINT('',(1.,1.,0.5));\n"
         "#5=CARTESIAN_POINT('',(2.,0.,0.));\n#6=CARTESIAN_POINT('',(2.,1.,0.));\n"
         "#7=DIRECTION('',(0.,0.,1.));\n"
         "#10=( BOUNDED_SURFACE() B_SPLINE_SURFACE(2,1,((#1,#2),(#3,#4),(#5,#6)),.UNSPECIFIED.,.F.,.F.,.F.)\n"
         "B_SPLINE_SURFACE_WITH_KNOTS((3,3),(2,2),(0.,1.),(0.,2.5),.UNSPECIFIED.) GEOMETRIC_REPRESENTATION_ITEM()\n"
         "RATIONAL_B_SPLINE_SURFACE(((1.,0.5),(0.7,1.),(1.,1.))) REPRESENTATION_ITEM('') SURFACE() );\n"
         "#11=B_SPLINE_CURVE_WITH_KNOTS('',2,(#1,#3,#5,#6),.UNSPECIFIED.,.F.,.F.,(3,1,3),(0.,0.5,1.),.UNSPECIFIED.);\n"
         "#12=VERTEX_POINT('',#1);\n"
         "#13=AXIS2_PLACEMENT_3D('',#1,#7,$);";
}

/// `valid_data()` with the first `from` replaced by `to`.
std::string with(const std::string& from, const std::string& to) {
  std::string d = valid_data();
  const auto at = d.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return d.replace(at, from.size(), to);
}

Result<void> checked(const std::string& data, InputUse use) {
  auto file = scan(make_file(data));
  if (!file) return Unexpected(file.error());
  return check_input(*file, use);
}

/// Expects a parse_error whose message names `id` and holds `words`.
void expect_refused(const std::string& data, InputUse use, const std::string& id, const std::string& words) {
  const auto r = checked(data, use);
  ASSERT_FALSE(r) << "accepted:\n" << data;
  EXPECT_EQ(r.error().code, Errc::parse_error) << r.error().message;
  EXPECT_NE(r.error().message.find("#" + id), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find(words), std::string::npos) << r.error().message;
}

TEST(InputCheck, AValidFileIsAcceptedForEveryUse) {
  for (InputUse use : {InputUse::cover, InputUse::suspect}) {
    const auto r = checked(valid_data(), use);
    EXPECT_TRUE(r) << r.error().message;
  }
}

TEST(InputCheck, ARequiredReferenceThatIsDanglingOmittedDerivedOrOfAnotherTypeIsRefused) {
  const std::vector<std::pair<std::string, std::string>> poles = {
      {"#888888", "not in the file"}, {"$", "is $"}, {"*", "is *"}, {"#7", "names #7, which is not a"}};
  for (InputUse use : {InputUse::cover, InputUse::suspect}) {
    for (const auto& [to, words] : poles) {
      expect_refused(with("((#1,#2),(#3", "((" + to + ",#2),(#3"), use, "10", words);
      expect_refused(with("(#1,#3,#5,#6)", "(#1," + to + ",#5,#6)"), use, "11", words);
      expect_refused(with("VERTEX_POINT('',#1)", "VERTEX_POINT(''," + to + ")"), use, "12", words);
      expect_refused(with("AXIS2_PLACEMENT_3D('',#1,", "AXIS2_PLACEMENT_3D(''," + to + ","), use, "13", words);
    }
  }
  // An optional direction may be omitted, but not name something else.
  expect_refused(with("#7,$);", "#7,#2);"), InputUse::suspect, "13", "not a DIRECTION");
}

TEST(InputCheck, DanglingReferencesAreRefusedExceptInManagementData) {
  expect_refused(valid_data() + "\n#20=SHAPE_REPRESENTATION('',(#10,#99),#21);\n#21=X();", InputUse::suspect, "20",
                 "#99, which is not in the file");
  // As koch__Leader_Shoulder_To_Elbow.STEP has it, and OCCT reads.
  const auto r = checked(valid_data() + "\n#30=PERSON_AND_ORGANIZATION(#18446744073709551615,#18446744073709551615);",
                         InputUse::cover);
  EXPECT_TRUE(r) << r.error().message;
}

TEST(InputCheck, ACycleOfReferencesIsRefusedAndALongChainIsNot) {
  expect_refused(valid_data() + "\n#20=EDGE_LOOP('',(#20));", InputUse::suspect, "20", "cycle");
  expect_refused(valid_data() + "\n#20=ORIENTED_EDGE('',*,*,#21,.T.);\n#21=EDGE_CURVE('',#20,#12,#11,.T.);",
                 InputUse::suspect, "2", "cycle");
  // 200 000 instances in one chain: the walk is iterative, so it cannot overflow the stack.
  std::string chain = valid_data();
  constexpr int n = 200000;
  for (int i = 100; i < 100 + n; ++i) chain += "\n#" + std::to_string(i) + "=X(#" + std::to_string(i + 1) + ");";
  chain += "\n#" + std::to_string(100 + n) + "=X();";
  EXPECT_TRUE(checked(chain, InputUse::suspect));
  chain.replace(chain.rfind("X()"), 3, "X(#100)");
  expect_refused(chain, InputUse::suspect, "100", "cycle");
}

TEST(InputCheck, NestingTooDeepIsRefusedByTheScanner) {
  const std::string deep = "#20=X(" + std::string(100000, '(') + std::string(100000, ')') + ");";
  const auto r = checked(valid_data() + "\n" + deep, InputUse::suspect);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("nested too deeply"), std::string::npos) << r.error().message;
}

TEST(InputCheck, AbsurdMagnitudesAreRefusedWithTheirEntity) {
  for (InputUse use : {InputUse::cover, InputUse::suspect}) {
    expect_refused(with("(1.,1.,0.5)", "(1.E308,1.,0.5)"), use, "4", "CARTESIAN_POINT holds 1e+308");
    expect_refused(with("(1.,1.,0.5)", "(1.,-3.E300,0.5)"), use, "4", "beyond the largest magnitude");
  }
  EXPECT_TRUE(checked(with("(1.,1.,0.5)", "(1.E11,1.,0.5)"), InputUse::cover));
  expect_refused(with("(0.,0.5,1.)", "(0.,0.5,1.E200)"), InputUse::cover, "11", "knot");
}

/// Invalid B-spline data that OCCT's reader drops (the face on it vanishes): refused in a cover,
/// passed in a suspect (a damaged suspect loses those slots, like any other damage).
TEST(InputCheck, InvalidBsplineDataIsRefusedInACoverOnly) {
  const std::vector<std::pair<std::string, std::pair<std::string, std::string>>> variants = {
      {"knots decreasing", {"(0.,0.5,1.)", "(0.,1.,0.5)"}},
      {"knots repeated", {"(0.,0.5,1.)", "(0.,0.5,0.5)"}},
      {"surface knots decreasing", {"(0.,2.5),.UNSPECIFIED.", "(2.5,0.),.UNSPECIFIED."}},
      {"multiplicity zero", {"(3,1,3)", "(3,0,3)"}},
      {"multiplicity negative", {"(3,1,3)", "(3,-1,3)"}},
      {"interior multiplicity above the degree", {"(3,1,3),(0.,0.5,1.)", "(3,3,3),(0.,0.5,1.)"}},
      {"end multiplicity above degree+1", {"(3,1,3)", "(4,1,2)"}},
      {"sum of multiplicities off", {"(3,1,3)", "(3,2,3)"}},
      {"fewer multiplicities than knots", {"(3,1,3)", "(3,4)"}},
      {"surface multiplicities off", {"(3,3),(2,2)", "(3,3),(2,3)"}},
      {"weight zero", {"((1.,0.5),", "((0.,0.5),"}},
      {"weight negative", {"((1.,0.5),", "((-1.,0.5),"}},
      {"weights grid ragged", {"(0.7,1.),", "(0.7),"}},
      {"degree 30", {"B_SPLINE_CURVE_WITH_KNOTS('',2,", "B_SPLINE_CURVE_WITH_KNOTS('',30,"}},
      {"degree 0", {"B_SPLINE_SURFACE(2,1,", "B_SPLINE_SURFACE(2,0,"}},
      {"poles fewer than the knots need", {"(#1,#3,#5,#6)", "(#1,#3,#5)"}},
      {"control grid ragged", {"(#3,#4),(#5", "(#3),(#5"}},
      {"knots not reals", {"(0.,0.5,1.)", "(0.,'a',1.)"}},
  };
  for (const auto& [name, edit] : variants) {
    SCOPED_TRACE(name);
    const std::string data = with(edit.first, edit.second);
    const auto cover = checked(data, InputUse::cover);
    ASSERT_FALSE(cover) << name;
    EXPECT_EQ(cover.error().code, Errc::parse_error);
    EXPECT_TRUE(cover.error().message.find("#10") != std::string::npos || cover.error().message.find("#11") != std::string::npos)
        << cover.error().message;
    EXPECT_TRUE(checked(data, InputUse::suspect)) << name;
  }
}

// Smoke mode of input_check_fuzz, with the normal compiler: mutated copies of the valid file and
// its hostile variants never crash the check, every refusal is a parse_error naming an entity,
// and what passes as a cover passes as a suspect. KNOTMARK_SEED repeats a run.
TEST(InputCheck, MutatedInputsKeepTheCheckInvariants) {
  const auto seed = static_cast<unsigned>(test_support::seed_or_environment(std::random_device{}()));
  std::printf("InputCheck seed %u (set KNOTMARK_SEED to repeat)\n", seed);
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  static const std::string tokens[] = {"#", "#1", "#10", "#99", "$", "*", "(", ")", ",", "1.E300", "-1.", "0.", "'", ";"};
  const std::string base = valid_data();
  int refused = 0;
  for (int i = 0; i < 3000; ++i) {
    std::string data = base;
    for (int k = 1 + static_cast<int>(rng() % 3); k > 0; --k) {
      const std::size_t at = rng() % data.size();
      if (rng() % 2) data.insert(at, tokens[rng() % std::size(tokens)]);
      else data.erase(at, 1 + rng() % 4);
    }
    auto file = scan(make_file(data));
    if (!file) continue;
    const auto cover = check_input(*file, InputUse::cover);
    const auto suspect = check_input(*file, InputUse::suspect);
    ASSERT_FALSE(cover && !suspect) << data;
    for (const auto* r : {&cover, &suspect})
      if (!*r) {
        ASSERT_EQ(r->error().code, Errc::parse_error) << data;
        ASSERT_NE(r->error().message.find('#'), std::string::npos) << r->error().message;
      }
    refused += !cover;
  }
  std::printf("InputCheck: %d of 3000 mutated inputs refused as covers\n", refused);
  EXPECT_GT(refused, 0);
}

TEST(InputCheck, EveryCorpusFilePassesAsACover) {
  const auto files = test::corpus_files();
  if (files.empty()) GTEST_SKIP() << "no corpus at " << test::corpus_dir();
  for (const auto& path : files) {
    const auto t0 = std::chrono::steady_clock::now();
    auto file = scan_input(path, InputUse::cover);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_TRUE(file) << file.error().message;
    std::printf("%-50s scan + check %.4f s\n", path.filename().c_str(), s);
  }
}

TEST(InputCheck, AFifoIsRefusedWithoutBlocking) {
  const auto fifo = std::filesystem::temp_directory_path() / ("knotmark-fifo-" + std::to_string(::getpid()));
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto r = scan_input(fifo, InputUse::suspect);  // with no writer, a blocking open never returns
  std::filesystem::remove(fifo);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::io_error);
  EXPECT_NE(r.error().message.find("not a regular file"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace knotmark::step
