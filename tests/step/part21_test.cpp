#include "step/part21.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>

#include "step_test_support.h"
#include "support/temp_dir.h"

namespace knotmark::step {
namespace {

using test::make_file;

Part21File scan_ok(const std::string& text) {
  auto f = scan(text);
  EXPECT_TRUE(f.has_value()) << (f ? "" : f.error().message);
  if (!f) std::abort();
  return std::move(*f);
}

std::string scan_error(const std::string& text) {
  auto f = scan(text);
  EXPECT_FALSE(f.has_value()) << "scanned although it should not";
  if (f) return {};
  EXPECT_EQ(f.error().code, Errc::parse_error);
  return f.error().message;
}

TEST(Part21Scan, FindsInstancesWithExactByteRanges) {
  // Given a file with a simple, a complex and a multi-line instance
  const std::string data =
      "#1 = CARTESIAN_POINT('',(0.,1.E-05,-3.680416821911E-02));\n"
      "#20=( BOUNDED_CURVE() B_SPLINE_CURVE(1,(#1,#1),.UNSPECIFIED.,.F.,.F.)\n  CURVE() );\n"
      "#3 = PRODUCT('a;b','c#2=d','',\n   (#1));";
  const auto f = scan_ok(make_file(data));
  // Then every instance is found with its id and its text from '#' to ';'
  ASSERT_EQ(f.instances().size(), 3u);
  EXPECT_EQ(f.text(f.instances()[0]), "#1 = CARTESIAN_POINT('',(0.,1.E-05,-3.680416821911E-02));");
  EXPECT_EQ(f.instances()[1].id, 20u);
  EXPECT_TRUE(f.instances()[1].complex);
  EXPECT_EQ(f.text(f.instances()[2]), "#3 = PRODUCT('a;b','c#2=d','',\n   (#1));");
  EXPECT_EQ(f.type_name(f.instances()[0]), "CARTESIAN_POINT");
  EXPECT_EQ(f.type_name(f.instances()[1]), "");
  EXPECT_EQ(f.max_id(), 20u);
  ASSERT_NE(f.find(3), nullptr);
  EXPECT_EQ(f.find(3)->id, 3u);
  EXPECT_EQ(f.find(4), nullptr);
  EXPECT_EQ(f.text(f.header()).substr(0, 7), "HEADER;");
  EXPECT_EQ(f.text(f.header()).substr(f.header().size() - 7), "ENDSEC;");
}

TEST(Part21Scan, StringsAndCommentsAreNotStructure) {
  const std::string data =
      "#1 = X('it''s ; #9 = Y(); /* no */', 'ab\\X2\\00E9\\X0\\\\S\\a\\X\\E9');\n"
      "/* a comment with ; and #5 = Z(); and ' */\n"
      "#2 /* here */ = /* there */ Y( /* in */ 1 , /* ; */ 'x' ) /* before ; */ ;";
  const auto f = scan_ok(make_file(data));
  ASSERT_EQ(f.instances().size(), 2u);
  auto p = parse_instance(f, f.instances()[0]);
  ASSERT_TRUE(p) << p.error().message;
  ASSERT_EQ(p->records[0].params.size(), 2u);
  EXPECT_EQ(p->records[0].params[0].name, "it''s ; #9 = Y(); /* no */");
  auto q = parse_instance(f, f.instances()[1]);
  ASSERT_TRUE(q) << q.error().message;
  EXPECT_EQ(q->records[0].params[0].integer, 1);
  EXPECT_EQ(q->records[0].params[1].name, "x");
}

TEST(Part21Parse, BuildsTheParameterTree) {
  const std::string data =
      "#7 = THING('n',LENGTH_MEASURE(1.),.T.,$,*,\"0FF\",((1,2),(3)),#12,-42,4.163336342344340700E-017,0.,"
      "!USER_TYPE(.ENUM_X.),());";
  const auto f = scan_ok(make_file(data));
  auto p = parse_instance(f, f.instances()[0]);
  ASSERT_TRUE(p) << p.error().message;
  const auto& a = p->records[0].params;
  ASSERT_EQ(a.size(), 13u);
  using K = Param::Kind;
  EXPECT_EQ(a[0].kind, K::string);
  EXPECT_EQ(a[1].kind, K::typed);
  EXPECT_EQ(a[1].name, "LENGTH_MEASURE");
  ASSERT_EQ(a[1].items.size(), 1u);
  EXPECT_EQ(a[1].items[0].real, 1.0);
  EXPECT_EQ(a[2].kind, K::enumeration);
  EXPECT_EQ(a[2].name, "T");
  EXPECT_EQ(a[3].kind, K::omitted);
  EXPECT_EQ(a[4].kind, K::derived);
  EXPECT_EQ(a[5].kind, K::binary);
  EXPECT_EQ(f.text(a[5].text), "\"0FF\"");
  ASSERT_EQ(a[6].kind, K::list);
  ASSERT_EQ(a[6].items.size(), 2u);
  EXPECT_EQ(a[6].items[0].items[1].integer, 2);
  EXPECT_EQ(a[7].kind, K::ref);
  EXPECT_EQ(a[7].ref, 12u);
  EXPECT_EQ(a[8].kind, K::integer);
  EXPECT_EQ(a[8].integer, -42);
  EXPECT_EQ(a[9].kind, K::real);
  EXPECT_EQ(a[9].real, std::strtod("4.163336342344340700E-017", nullptr));
  EXPECT_EQ(a[10].real, 0.0);
  EXPECT_EQ(a[11].name, "!USER_TYPE");
  EXPECT_EQ(a[12].kind, K::list);
  EXPECT_TRUE(a[12].items.empty());
  EXPECT_EQ(f.text(a[6].text), "((1,2),(3))");
}

TEST(Part21Parse, RealsReadLikeStrtod) {
  for (const char* token : {"1.", "1.E-05", "-3.680416821911E-02", "4.163336342344340700E-017", "0.", "+2.5", "-0.",
                            "1.7976931348623157E308", "4.9406564584124654E-324", "12"}) {
    double x = 0.0;
    ASSERT_TRUE(parse_real(token, x)) << token;
    EXPECT_EQ(x, std::strtod(token, nullptr)) << token;
  }
  double x = 0.0;
  EXPECT_FALSE(parse_real("1.5x", x));
  EXPECT_FALSE(parse_real("", x));
}

TEST(Part21Scan, SeveralDataSectionsAndEdition3DataHeaders) {
  const std::string text =
      "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION((''),'2;1');\nENDSEC;\n"
      "DATA;\n#1=A();\nENDSEC;\nDATA('second',('SCHEMA_X'));\n#2=B(#1);\n#3=C();\nENDSEC;\nEND-ISO-10303-21;\ntrailing\n";
  const auto f = scan_ok(text);
  ASSERT_EQ(f.data_sections().size(), 2u);
  ASSERT_EQ(f.instances().size(), 3u);
  EXPECT_EQ(f.instances()[0].section, 0u);
  EXPECT_EQ(f.instances()[2].section, 1u);
  EXPECT_EQ(f.text(f.data_sections()[1].text).substr(0, 5), "DATA(");
  EXPECT_EQ(text.substr(f.end_marker_end()), "\ntrailing\n");
}

TEST(Part21Scan, CrlfFilesKeepTheirNewline) {
  const auto f = scan_ok(make_file("#1=A();", "\r\n"));
  EXPECT_EQ(f.newline(), "\r\n");
  EXPECT_EQ(scan_ok(make_file("#1=A();")).newline(), "\n");
}

TEST(Part21Errors, EmptyBlankAndBinaryInput) {
  EXPECT_EQ(scan_error("").rfind("empty file", 0), 0u);
  EXPECT_EQ(scan_error("  \n /* only a comment */ \n").rfind("empty file", 0), 0u);
  std::string garbage;
  std::srand(7);
  for (int i = 0; i < 4096; ++i) garbage += static_cast<char>(std::rand() & 0xFF);
  const auto message = scan_error(garbage);
  EXPECT_EQ(message.rfind("not a STEP file", 0), 0u) << message;
  EXPECT_NE(message.find("binary"), std::string::npos) << message;
  EXPECT_EQ(scan_error("solid ascii stl\nfacet normal 0 0 1\n").rfind("not a STEP file", 0), 0u);
}

TEST(Part21Errors, TruncatedFilesAtTenFiftyAndNinetyNinePercent) {
  std::string data;
  for (int i = 1; i <= 200; ++i)
    data += "#" + std::to_string(i) + " = CARTESIAN_POINT('p" + std::to_string(i) + "',(1.,2.,3.));\n";
  const std::string text = make_file(data);
  for (double fraction : {0.10, 0.50, 0.99}) {
    SCOPED_TRACE(fraction);
    const auto message = scan_error(text.substr(0, static_cast<std::size_t>(static_cast<double>(text.size()) * fraction)));
    EXPECT_EQ(message.rfind("truncated file", 0), 0u) << message;
    EXPECT_NE(message.find("line "), std::string::npos) << message;
  }
  // Exactly at the end of an instance, or before END-ISO-10303-21: still truncated, with the reason.
  const auto before_endsec = text.substr(0, text.find("ENDSEC;\nEND-ISO"));
  EXPECT_NE(scan_error(before_endsec).find("missing ENDSEC"), std::string::npos);
  const auto before_end = text.substr(0, text.find("END-ISO"));
  EXPECT_NE(scan_error(before_end).find("missing END-ISO-10303-21"), std::string::npos);
  EXPECT_NE(scan_error(make_file("#1=A('unterminated);")).find("truncated file"), std::string::npos);
  EXPECT_NE(scan_error(make_file("#1=A(); /* unterminated")).find("unterminated comment"), std::string::npos);
}

TEST(Part21Errors, SyntaxErrorsInsideAnEntityNameLineAndColumn) {
  struct Case { const char* data; const char* expect; };
  for (const Case& c : {Case{"#1=A(1,,2);", "expected a parameter"}, Case{"#1=A(1 2);", "expected ',' or ')'"},
                        Case{"#1=A(1.5.3);", "malformed number"}, Case{"#1=A(.T);", "closing the enumeration"},
                        Case{"#1=A(#);", "digits after '#'"}, Case{"#1 A(1);", "'=' after the entity id"},
                        Case{"#1=A(1) #2=B();", "';' ending the entity"}, Case{"#1=(A(1) 5);", "entity type name"},
                        Case{"#1=A(\"9F\");", "binary literal"}, Case{"#1=A(1);X", "expected an entity instance"},
                        Case{"#1=A(99999999999999999999);", "integer out of range"},
                        Case{"#1=A(1)\x01;", "byte 0x01"}}) {
    SCOPED_TRACE(c.data);
    const auto message = scan_error(make_file(std::string("#5=OK();\n") + c.data));
    EXPECT_EQ(message.rfind("syntax error at line 10, column ", 0), 0u) << message;
    EXPECT_NE(message.find(c.expect), std::string::npos) << message;
  }
  // The entity is named with its start position.
  const auto message = scan_error(make_file("#5=OK();\n#77 = A(1,\n  ,2);"));
  EXPECT_NE(message.find("in entity #77 starting at line 10, column 1"), std::string::npos) << message;
  EXPECT_NE(message.find("line 11, column 3"), std::string::npos) << message;
}

TEST(Part21Errors, DuplicateIdsAndDeepNestingAreRefused) {
  const auto dup = scan_error(make_file("#1=A();\n#2=B();\n#1=C();"));
  EXPECT_EQ(dup.rfind("duplicate entity id #1", 0), 0u) << dup;
  const auto deep = scan_error(make_file("#1=A(" + std::string(10000, '(') + std::string(10000, ')') + ");"));
  EXPECT_NE(deep.find("nested too deeply"), std::string::npos) << deep;
}

TEST(Part21Errors, MissingFileAndDirectoryAreIoErrors) {
  auto missing = scan_file("/nonexistent/knotmark/none.stp");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Errc::io_error);
  EXPECT_NE(missing.error().message.find("no such file"), std::string::npos);
  auto dir = scan_file(std::filesystem::temp_directory_path());
  ASSERT_FALSE(dir);
  EXPECT_EQ(dir.error().code, Errc::io_error);
  EXPECT_NE(dir.error().message.find("directory"), std::string::npos);
}

TEST(Part21Errors, EveryKindOfBadFileOnDiskGetsItsOwnMessage) {
  // Given one file on disk per kind of bad input
  const test_support::TempDir temp("knotmark-bad-");
  const std::filesystem::path& dir = temp.path();
  std::string good;
  for (int i = 1; i <= 100; ++i) good += "#" + std::to_string(i) + " = CARTESIAN_POINT('',(1.,2.,3.));\n";
  good = make_file(good);
  std::string garbage;
  for (int i = 0; i < 2048; ++i) garbage += static_cast<char>((i * 7919 + 13) & 0xFF);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"empty", ""},
      {"binary", garbage},
      {"truncated10", good.substr(0, good.size() / 10)},
      {"truncated50", good.substr(0, good.size() / 2)},
      {"truncated99", good.substr(0, good.size() * 99 / 100)},
      {"syntax", make_file("#1 = CARTESIAN_POINT('',(1.,2.;3.));")},
      {"duplicate", make_file("#1 = A();\n#1 = B();")},
  };
  std::map<std::string, std::string> kinds;  // message start -> case
  for (const auto& [name, bytes] : cases) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    auto f = scan_file(dir / name);
    ASSERT_FALSE(f) << name;
    EXPECT_EQ(f.error().code, Errc::parse_error) << name;
    std::printf("%-12s %s\n", name.c_str(), f.error().message.c_str());
    // The message names the file and starts (after it) with the kind of problem.
    const auto& m = f.error().message;
    ASSERT_EQ(m.rfind(name + ": ", 0), 0u) << m;
    const auto kind = m.substr(name.size() + 2, m.find_first_of(":(", name.size() + 2) - name.size() - 2);
    kinds.emplace(kind.substr(0, kind.find(" at ")), name);
  }
  // Then empty, binary, truncated, syntax and duplicate are told apart by their messages
  EXPECT_EQ(kinds.size(), 5u);
  for (const auto& [kind, name] : kinds) std::printf("kind '%s' (e.g. %s)\n", kind.c_str(), name.c_str());
  auto missing = scan_file(dir / "missing");
  auto folder = scan_file(dir);
  ASSERT_FALSE(missing);
  ASSERT_FALSE(folder);
  EXPECT_EQ(missing.error().code, Errc::io_error);
  EXPECT_EQ(folder.error().code, Errc::io_error);
  EXPECT_NE(missing.error().message, folder.error().message);
}

TEST(Part21Text, ScanInstanceTextAcceptsExactlyOneInstance) {
  auto ok = scan_instance_text("#12 = A(1,'x;');");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(*ok, 12u);
  EXPECT_FALSE(scan_instance_text("#12 = A(1); #13 = B();"));
  EXPECT_FALSE(scan_instance_text("#12 = A(1"));
  EXPECT_FALSE(scan_instance_text("A(1);"));
}

}  // namespace
}  // namespace knotmark::step
