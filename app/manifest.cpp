#include "manifest.h"

#include <boost/spirit/home/x3.hpp>

#include <algorithm>
#include <utility>

namespace knotmark::app {

namespace {

namespace x3 = boost::spirit::x3;

// RFC 4180: a field is quoted ("" stands for one quote; commas and line breaks are text) or bare
// (no comma, quote or line break); a record is fields separated by commas, ended by a line break.
const auto quoted_field = x3::rule<struct quoted_field, std::string>{} =
    '"' >> *((x3::lit("\"\"") >> x3::attr('"')) | ~x3::char_('"')) >> '"';
const auto bare_field = x3::rule<struct bare_field, std::string>{} = *~x3::char_(",\"\r\n");
const auto record = (quoted_field | bare_field) % ',';
const auto record_end = x3::lit("\r\n") | x3::lit('\n') | x3::eoi;

using Iterator = std::string_view::const_iterator;

std::size_t lines_in(Iterator from, Iterator to) { return std::size_t(std::count(from, to, '\n')); }

// Why a record stopped at `at`, before a line break.
std::string why_stopped(Iterator record_start, Iterator at) {
  const bool field_start = at == record_start || at[-1] == ',';
  if (*at == '"') return field_start ? "a quoted field that is not closed"
                                     : "a quote inside an unquoted field (quote the field and double the quote)";
  if (!field_start && at[-1] == '"') return "text after a closing quote";
  return "a carriage return outside quotes";
}

}  // namespace

Result<std::vector<ManifestRow>> parse_manifest(std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  if (const auto nul = text.find('\0'); nul != std::string_view::npos)
    return fail(Errc::parse_error, "line " + std::to_string(1 + std::count(text.begin(), text.begin() + nul, '\n')) +
                                       ": a NUL byte");
  std::vector<ManifestRow> rows;
  bool first = true;
  std::size_t line = 1;
  Iterator at = text.begin();
  const Iterator end = text.end();
  while (at != end) {
    if (*at == '#' || *at == '\n' || (*at == '\r' && at + 1 != end && at[1] == '\n')) {
      at = std::find(at, end, '\n');
      if (at != end) ++at;
      ++line;
      continue;
    }
    const std::size_t row = line;
    const Iterator start = at;
    std::vector<std::string> fields;
    x3::parse(at, end, record, fields);
    const Iterator stopped = at;
    if (!x3::parse(at, end, record_end)) {
      const std::size_t at_line = line + lines_in(start, stopped);
      return fail(Errc::parse_error, "row " + std::to_string(row) +
                                         (at_line == row ? "" : " (line " + std::to_string(at_line) + ")") + ": " +
                                         why_stopped(start, stopped));
    }
    line += lines_in(start, at);
    if (std::exchange(first, false) && !fields.empty() && fields[0] == "input") continue;
    if (fields.size() < 3 || fields.size() > 4)
      return fail(Errc::parse_error, "row " + std::to_string(row) + ": want input,output,message[,recipient], got " +
                                         std::to_string(fields.size()) + (fields.size() == 1 ? " field" : " fields"));
    if (fields[0].empty() || fields[1].empty())
      return fail(Errc::parse_error, "row " + std::to_string(row) + ": empty " + (fields[0].empty() ? "input" : "output") +
                                         " path");
    rows.push_back({row, std::move(fields[0]), std::move(fields[1]), std::move(fields[2]),
                    fields.size() > 3 ? std::move(fields[3]) : std::string()});
  }
  return rows;
}

}  // namespace knotmark::app
