// The batch manifest parser: RFC 4180 records (quoted commas, doubled quotes, line breaks), a
// byte order mark before the header, comments, and errors that name the row.
#include <gtest/gtest.h>

#include "manifest.h"

namespace knotmark::app {
namespace {

std::vector<ManifestRow> rows_of(std::string_view text) {
  auto rows = parse_manifest(text);
  EXPECT_TRUE(rows) << (rows ? "" : rows.error().message);
  return rows ? *rows : std::vector<ManifestRow>{};
}

std::string error_of(std::string_view text) {
  auto rows = parse_manifest(text);
  EXPECT_FALSE(rows) << "parsed " << (rows ? rows->size() : 0) << " rows";
  return rows ? "" : rows.error().message;
}

TEST(Manifest, ByteOrderMarkBeforeTheHeaderIsSkippedWithTheHeader) {
  const auto rows = rows_of("\xEF\xBB\xBFinput,output,message,recipient\r\na.step,b.step,lot 7,ACME\r\n");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].input, "a.step");
  EXPECT_EQ(rows[0].recipient, "ACME");
  EXPECT_EQ(rows[0].row, 2u);
}

TEST(Manifest, QuotedFieldsHoldCommasDoubledQuotesAndLineBreaks) {
  const auto rows = rows_of("\"a,1.step\",b.step,\"say \"\"hi\"\"\nand bye\",\"Jo\r\nSmith\"\nc.step,d.step,m\n");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].input, "a,1.step");
  EXPECT_EQ(rows[0].message, "say \"hi\"\nand bye");
  EXPECT_EQ(rows[0].recipient, "Jo\r\nSmith");
  EXPECT_EQ(rows[1].row, 4u) << "the row number is the line the row starts on";
  EXPECT_EQ(rows[1].recipient, "");
}

TEST(Manifest, BackslashesAreText) {
  const auto rows = rows_of("C:\\parts\\a.step,out\\a.step,line\\n\n");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].input, "C:\\parts\\a.step");
  EXPECT_EQ(rows[0].message, "line\\n");
}

TEST(Manifest, CommentsAndBlankLinesBetweenRowsAreSkipped) {
  const auto rows = rows_of("# a comment with a \" quote\n\n\r\na.step,b.step,m\n# another\nc.step,d.step,n");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].row, 4u);
  EXPECT_EQ(rows[1].row, 6u);
  EXPECT_EQ(rows[1].message, "n");
}

TEST(Manifest, MalformedRowsAreRefusedWithTheirRowNumber) {
  EXPECT_EQ(error_of("a.step,b.step,m\nc.step,\"d.step,m\n"), "row 2: a quoted field that is not closed");
  EXPECT_EQ(error_of("a.step,b\"c.step,m\n"), "row 1: a quote inside an unquoted field (quote the field and double the quote)");
  EXPECT_EQ(error_of("a.step,\"b.step\"x,m\n"), "row 1: text after a closing quote");
  EXPECT_EQ(error_of("a.step,\"b\n.step\"x,m\n"), "row 1 (line 2): text after a closing quote");
  EXPECT_EQ(error_of("a.step,b.step,m\ra.step\n"), "row 1: a carriage return outside quotes");
  EXPECT_EQ(error_of("input,output\na.step,b.step\n"), "row 2: want input,output,message[,recipient], got 2 fields");
  EXPECT_EQ(error_of("a.step,,m\n"), "row 1: empty output path");
  EXPECT_EQ(error_of(std::string_view("a.step,b.step,m\nc\0.step,d.step,m\n", 33)), "line 2: a NUL byte");
}

TEST(Manifest, OnlyTheFirstRowCanBeTheHeader) {
  const auto rows = rows_of("a.step,b.step,m\ninput,output,message\n");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].input, "input");
}

}  // namespace
}  // namespace knotmark::app
