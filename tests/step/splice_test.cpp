#include "step/splice.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "step_test_support.h"

namespace knotmark::step {
namespace {

using test::make_file;
using test::scanned;

const std::string data =
    "#1 = CARTESIAN_POINT('',(0.,0.,0.));\n/* keep me */\n#2=CARTESIAN_POINT('',(1.,0.,0.));\n"
    "#7 = LINE('l',#1,#3);\n#3 = VECTOR('',#4,1.);\n#4=DIRECTION('',(1.,0.,0.));";

TEST(SpliceWriter, ReplacesAndAppendsAndTouchesNothingElse) {
  for (const std::string newline : {"\n", "\r\n"}) {
    SCOPED_TRACE(newline.size());
    const auto f = scanned(make_file(data, newline));
    SpliceWriter w(f);
    ASSERT_TRUE(w.replace(2, "#2 = CARTESIAN_POINT('moved',(1.5,0.,0.));"));
    const auto a = w.reserve_id();
    const auto b = w.reserve_id();
    EXPECT_EQ(a, 8u);
    EXPECT_EQ(b, 9u);
    ASSERT_TRUE(w.append(a, "#8 = CARTESIAN_POINT('',(2.,0.,0.));"));
    ASSERT_TRUE(w.append(b, "#9 = LINE('',#8,#3);"));
    auto out = w.write();
    ASSERT_TRUE(out) << out.error().message;
    auto marked = scan(*out);
    ASSERT_TRUE(marked) << marked.error().message;
    auto report = check_splice(f, *marked);
    ASSERT_TRUE(report) << report.error().message;
    EXPECT_EQ(report->changed, (std::vector<std::uint64_t>{2}));
    EXPECT_EQ(report->appended, (std::vector<std::uint64_t>{8, 9}));
    // The appended block sits after the last instance, before ENDSEC, each on its own line.
    EXPECT_NE(out->find("#4=DIRECTION('',(1.,0.,0.));" + newline + "#8 = CARTESIAN_POINT('',(2.,0.,0.));" + newline +
                        "#9 = LINE('',#8,#3);" + newline + "ENDSEC;"),
              std::string::npos);
    EXPECT_NE(out->find("/* keep me */"), std::string::npos);
  }
}

TEST(SpliceWriter, AppendsAfterTheLastDataSection) {
  const std::string text = "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION((''),'2;1');\nENDSEC;\nDATA;\n#1=A();\nENDSEC;\n"
                           "DATA;\nENDSEC;\nEND-ISO-10303-21;\n";
  const auto f = scanned(text);
  SpliceWriter w(f);
  const auto id = w.reserve_id();
  ASSERT_TRUE(w.append(id, "#2=B(#1);"));
  auto marked = scan(*w.write());
  ASSERT_TRUE(marked);
  EXPECT_EQ(marked->find(2)->section, 1u);
  auto report = check_splice(f, *marked);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->appended.size(), 1u);
}

TEST(SpliceWriter, RefusesWhatWouldBreakTheFile) {
  const auto f = scanned(make_file(data));
  SpliceWriter w(f);
  EXPECT_EQ(w.replace(5, "#5=A();").error().code, Errc::invalid_argument);        // no such id
  EXPECT_FALSE(w.replace(2, "#3 = CARTESIAN_POINT('',(1.,0.,0.));"));             // another id
  EXPECT_FALSE(w.replace(2, "#2 = CARTESIAN_POINT('',(1.,0.,0.)"));               // not one instance
  EXPECT_FALSE(w.replace(2, "#2 = A(); #9 = B();"));                             // two instances
  ASSERT_TRUE(w.replace(2, "#2 = A();"));
  EXPECT_FALSE(w.replace(2, "#2 = B();"));                                       // twice
  EXPECT_FALSE(w.append(8, "#8 = A();"));                                        // not reserved
  const auto id = w.reserve_id();
  EXPECT_FALSE(w.write());                                                       // reserved, never appended
  ASSERT_TRUE(w.append(id, "#8 = A();"));
  EXPECT_FALSE(w.append(id, "#8 = A();"));
  EXPECT_TRUE(w.write());
}

TEST(CheckSplice, FindsEveryKindOfForeignChange) {
  const std::string text = make_file(data);
  const auto f = scanned(text);
  const auto expect_refused = [&](std::string changed, const char* what) {
    SCOPED_TRACE(what);
    auto g = scan(changed);
    ASSERT_TRUE(g) << g.error().message;
    auto report = check_splice(f, *g);
    EXPECT_FALSE(report) << what;
    if (!report) {
      EXPECT_EQ(report.error().code, Errc::verification_failed);
    }
  };
  const auto replaced = [&](std::string from, std::string to) {
    std::string s = text;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  expect_refused(replaced("'test ''file'''", "'test ''File'''"), "header byte");
  expect_refused(replaced("/* keep me */", "/* keep me! */"), "comment between instances");
  expect_refused(replaced("\n#7 = LINE", "\n\n#7 = LINE"), "spacing between instances");
  expect_refused(replaced("#7 = LINE('l',#1,#3);\n#3", "#3"), "instance removed");
  expect_refused(replaced("ENDSEC;\nEND-ISO", "ENDSEC;\n\nEND-ISO"), "tail");
  expect_refused(replaced("\nENDSEC;\nEND", "\n#5=A();\nENDSEC;\nEND"), "appended id not above the maximum");
  expect_refused(replaced("\nENDSEC;\nEND", "\n/* x */ #9=A();\nENDSEC;\nEND"), "non-blank bytes before an appended instance");
  expect_refused(replaced("\nENDSEC;\nEND", "\n#9=A();\n\nENDSEC;\nEND"), "bytes after the appended instances");
  auto same = check_splice(f, f);
  ASSERT_TRUE(same);
  EXPECT_TRUE(same->changed.empty());
  // A changed instance text is allowed, and reported.
  auto g = scan(replaced("#7 = LINE('l',#1,#3);", "#7 = LINE('l', #1, #3);"));
  auto report = check_splice(f, *g);
  ASSERT_TRUE(report);
  EXPECT_EQ(report->changed, (std::vector<std::uint64_t>{7}));
}

}  // namespace
}  // namespace knotmark::step
