#include "step/part21.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <system_error>

namespace knotmark::step {
namespace {

/// Deeper nesting than any real file (B-spline weight grids nest 3 levels) is refused, so that
/// hostile input cannot exhaust the stack of the recursive parser.
constexpr int max_nesting = 64;

bool is_letter(unsigned char c) noexcept { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool is_digit(unsigned char c) noexcept { return c >= '0' && c <= '9'; }
bool is_keyword_char(unsigned char c) noexcept { return is_letter(c) || is_digit(c); }
bool is_hex(unsigned char c) noexcept {
  return is_digit(c) || (c >= 'A' && c <= 'F') || (c >= 'a' && c <= 'f');
}
bool is_blank(unsigned char c) noexcept {
  return c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == '\f' || c == '\v';
}

std::string line_column(std::string_view bytes, std::size_t offset) {
  offset = std::min(offset, bytes.size());
  const auto head = bytes.substr(0, offset);
  const std::size_t line = 1 + std::count(head.begin(), head.end(), '\n');
  const std::size_t last_nl = head.rfind('\n');
  const std::size_t column = 1 + (last_nl == std::string_view::npos ? offset : offset - last_nl - 1);
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

std::string byte_name(unsigned char c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", c);
  return buf;
}

/// Recursive-descent Part 21 reader over a byte buffer. Hand-written because no maintained
/// library keeps byte positions (see the header). With a null output it only validates, which
/// is the fast path of scan().
class Reader {
 public:
  explicit Reader(std::string_view bytes, std::size_t pos = 0) : s_(bytes), pos_(pos) {}

  std::size_t pos() const noexcept { return pos_; }
  void set_pos(std::size_t p) noexcept { pos_ = p; }
  bool at_end() const noexcept { return pos_ >= s_.size(); }
  unsigned char peek() const noexcept { return at_end() ? 0 : static_cast<unsigned char>(s_[pos_]); }
  bool failed() const noexcept { return !error_.empty(); }
  const std::string& error() const noexcept { return error_; }
  /// Context for messages, e.g. "in the HEADER section".
  void set_context(std::string context) { context_ = std::move(context); }
  /// The entity being read, named in messages; its position is computed only on failure, since
  /// line counting is O(file size).
  void set_entity(std::uint64_t id, std::size_t begin) noexcept {
    entity_id_ = id;
    entity_begin_ = begin;
  }

  bool fail_at(std::size_t offset, std::string_view kind, std::string_view what) {
    if (error_.empty()) {
      error_ = std::string(kind) + " at " + line_column(s_, offset);
      if (!context_.empty()) error_ += " " + context_;
      if (entity_id_ != 0)
        error_ += " in entity #" + std::to_string(entity_id_) + " starting at " + line_column(s_, entity_begin_);
      error_ += ": ";
      error_ += what;
    }
    return false;
  }
  bool syntax(std::string_view what) { return fail_at(pos_, "syntax error", what); }
  bool truncated(std::string_view what) { return fail_at(pos_, "truncated file", what); }

  /// Skips blanks and comments. Fails only on an unterminated comment.
  bool skip_blanks() {
    while (pos_ < s_.size()) {
      const auto c = static_cast<unsigned char>(s_[pos_]);
      if (is_blank(c)) {
        ++pos_;
      } else if (c == '/' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '*') {
        const std::size_t close = s_.find("*/", pos_ + 2);
        if (close == std::string_view::npos) return truncated("unterminated comment");
        pos_ = close + 2;
      } else {
        break;
      }
    }
    return true;
  }

  /// Describes the byte at the cursor for an error message.
  std::string unexpected() const {
    if (at_end()) return "end of file";
    const auto c = peek();
    if (c < 0x20 || c >= 0x7F) return "byte " + byte_name(c);
    return std::string("'") + static_cast<char>(c) + "'";
  }

  bool expect(char c, std::string_view what) {
    if (!skip_blanks()) return false;
    if (at_end()) return truncated(std::string("expected ") + std::string(what));
    if (s_[pos_] != c) return syntax("expected " + std::string(what) + ", found " + unexpected());
    ++pos_;
    return true;
  }

  /// A keyword at the cursor (no blank skipping): [A-Za-z_][A-Za-z0-9_]*, with an optional '!'
  /// prefix for user-defined keywords.
  std::string_view keyword() {
    const std::size_t start = pos_;
    if (peek() == '!') ++pos_;
    if (!is_letter(peek())) {
      pos_ = start;
      return {};
    }
    while (pos_ < s_.size() && is_keyword_char(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    return s_.substr(start, pos_ - start);
  }

  /// A section keyword, which may contain '-' and digits (END-ISO-10303-21).
  std::string_view section_word() {
    const std::size_t start = pos_;
    while (pos_ < s_.size()) {
      const auto c = static_cast<unsigned char>(s_[pos_]);
      if (!(is_keyword_char(c) || c == '-')) break;
      ++pos_;
    }
    return s_.substr(start, pos_ - start);
  }

  /// `#digits` at the cursor. Fails on overflow or a missing number.
  bool instance_name(std::uint64_t& id) {
    const std::size_t start = pos_;
    ++pos_;  // '#'
    const std::size_t digits = pos_;
    while (pos_ < s_.size() && is_digit(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    if (pos_ == digits) {
      pos_ = start;
      return at_end() || pos_ + 1 >= s_.size() ? truncated("expected an entity id after '#'")
                                               : syntax("expected digits after '#'");
    }
    const auto [ptr, ec] = std::from_chars(s_.data() + digits, s_.data() + pos_, id);
    if (ec != std::errc() || ptr != s_.data() + pos_ || id == 0) {
      pos_ = start;
      return syntax("entity id out of range");
    }
    return true;
  }

  /// One parameter; with `out` the tree is built. Blanks before it are skipped.
  bool parameter(Param* out, int depth) {
    if (!skip_blanks()) return false;
    if (at_end()) return truncated("expected a parameter");
    if (depth > max_nesting) return syntax("parameters nested too deeply");
    const std::size_t start = pos_;
    const unsigned char c = peek();
    Param::Kind kind = Param::Kind::omitted;
    if (c == '(') {
      kind = Param::Kind::list;
      if (out) out->kind = kind;
      if (!list_items(out, depth)) return false;
    } else if (c == '#') {
      kind = Param::Kind::ref;
      std::uint64_t id = 0;
      if (!instance_name(id)) return false;
      if (out) out->ref = id;
    } else if (c == '$') {
      ++pos_;
    } else if (c == '*') {
      kind = Param::Kind::derived;
      ++pos_;
    } else if (c == '\'') {
      kind = Param::Kind::string;
      if (!string_literal()) return false;
      if (out) out->name = s_.substr(start + 1, pos_ - start - 2);
    } else if (c == '"') {
      kind = Param::Kind::binary;
      if (!binary_literal()) return false;
    } else if (c == '.') {
      kind = Param::Kind::enumeration;
      ++pos_;
      const auto name = keyword();
      if (name.empty()) return at_end() ? truncated("expected an enumeration") : syntax("expected an enumeration name after '.'");
      if (at_end()) return truncated("expected '.' closing the enumeration");
      if (peek() != '.') return syntax("expected '.' closing the enumeration, found " + unexpected());
      ++pos_;
      if (out) out->name = name;
    } else if (c == '+' || c == '-' || is_digit(c)) {
      bool is_real = false;
      if (!number(is_real)) return false;
      kind = is_real ? Param::Kind::real : Param::Kind::integer;
      if (out && !convert_number(start, is_real, *out)) return false;
    } else if (is_letter(c) || c == '!') {
      kind = Param::Kind::typed;
      const auto name = keyword();
      if (!expect('(', "'(' after the type name of a typed parameter")) return false;
      if (out) {
        out->name = name;
        out->items.emplace_back();
      }
      if (!parameter(out ? &out->items.back() : nullptr, depth + 1)) return false;
      if (!expect(')', "')' closing the typed parameter")) return false;
    } else {
      return syntax("expected a parameter, found " + unexpected());
    }
    if (out) {
      out->kind = kind;
      out->text = {start, pos_};
    }
    return true;
  }

  /// `( [param {, param}] )` at the cursor.
  bool list_items(Param* out, int depth) {
    ++pos_;  // '('
    if (!skip_blanks()) return false;
    if (peek() == ')') {
      ++pos_;
      return true;
    }
    for (;;) {
      Param* item = nullptr;
      if (out) item = &out->items.emplace_back();
      if (!parameter(item, depth + 1)) return false;
      if (!skip_blanks()) return false;
      if (at_end()) return truncated("expected ',' or ')' in a list");
      const char d = s_[pos_];
      ++pos_;
      if (d == ')') return true;
      if (d != ',') {
        --pos_;
        return syntax("expected ',' or ')' in a list, found " + unexpected());
      }
    }
  }

  /// `NAME ( params )` at the cursor (blanks already skipped).
  bool record(Record* out) {
    const std::size_t start = pos_;
    const auto name = keyword();
    if (name.empty()) {
      if (at_end()) return truncated("expected an entity type name");
      return syntax("expected an entity type name, found " + unexpected());
    }
    if (!skip_blanks()) return false;
    if (at_end()) return truncated("expected '(' after " + std::string(name));
    if (peek() != '(') return syntax("expected '(' after " + std::string(name) + ", found " + unexpected());
    const std::size_t open = pos_;
    Param params;
    if (!list_items(out ? &params : nullptr, 0)) return false;
    if (out) {
      out->name = name;
      out->text = {start, pos_};
      out->params_text = {open + 1, pos_ - 1};
      out->params = std::move(params.items);
    }
    return true;
  }

  /// The body of an instance after '=': a simple record or `( record+ )`, then ';'.
  bool instance_body(ParsedInstance* out, bool& is_complex) {
    if (!skip_blanks()) return false;
    if (at_end()) return truncated("expected an entity after '='");
    is_complex = peek() == '(';
    if (is_complex) {
      ++pos_;
      for (bool first = true;; first = false) {
        if (!skip_blanks()) return false;
        if (at_end()) return truncated("expected a record or ')' in a complex entity");
        if (peek() == ')') {
          if (first) return syntax("empty complex entity");
          ++pos_;
          break;
        }
        Record* rec = out ? &out->records.emplace_back() : nullptr;
        if (!record(rec)) return false;
      }
    } else {
      Record* rec = out ? &out->records.emplace_back() : nullptr;
      if (!record(rec)) return false;
    }
    return expect(';', "';' ending the entity");
  }

 private:
  bool string_literal() {
    ++pos_;  // opening quote
    for (;;) {
      const std::size_t q = s_.find('\'', pos_);
      if (q == std::string_view::npos) return truncated("unterminated string");
      for (std::size_t i = pos_; i < q; ++i) {
        const auto c = static_cast<unsigned char>(s_[i]);
        if (c < 0x20 && c != '\n' && c != '\r' && c != '\t') {
          pos_ = i;
          return syntax("control byte " + byte_name(c) + " inside a string");
        }
      }
      if (q + 1 < s_.size() && s_[q + 1] == '\'') {  // '' is an escaped quote
        pos_ = q + 2;
        continue;
      }
      pos_ = q + 1;
      return true;
    }
  }

  bool binary_literal() {
    ++pos_;
    const std::size_t first = pos_;
    while (pos_ < s_.size() && is_hex(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    if (at_end()) return truncated("unterminated binary literal");
    if (peek() != '"') return syntax("expected a hex digit or '\"' in a binary literal, found " + unexpected());
    if (pos_ == first || s_[first] > '3') return syntax("a binary literal starts with a digit 0-3");
    ++pos_;
    return true;
  }

  /// [+-] digits [. digits] [E [+-] digits]; an exponent without '.' is accepted as a real.
  /// Range errors are found here too (not only when building the tree), so that scan() and
  /// parse_instance() agree on every input.
  bool number(bool& is_real) {
    const std::size_t start = pos_;
    if (peek() == '+' || peek() == '-') ++pos_;
    const std::size_t digits = pos_;
    while (is_digit(peek())) ++pos_;
    if (pos_ == digits) return at_end() ? truncated("expected digits") : syntax("expected digits, found " + unexpected());
    const std::size_t int_digits = pos_ - digits;
    std::size_t exponent_digits = 0;
    std::size_t exponent_value = 0;
    if (peek() == '.') {
      is_real = true;
      ++pos_;
      while (is_digit(peek())) ++pos_;
    }
    if (peek() == 'E' || peek() == 'e') {
      is_real = true;
      ++pos_;
      if (peek() == '+' || peek() == '-') ++pos_;
      const std::size_t exp = pos_;
      while (is_digit(peek())) {
        if (exponent_value < 100000) exponent_value = exponent_value * 10 + (peek() - '0');
        ++pos_;
      }
      exponent_digits = pos_ - exp;
      if (exponent_digits == 0) return at_end() ? truncated("expected exponent digits") : syntax("expected exponent digits, found " + unexpected());
    }
    if (is_keyword_char(peek()) || peek() == '.') return syntax("malformed number, found " + unexpected());
    const auto token = s_.substr(start, pos_ - start);
    // Doubles reach 1.8E308 and (subnormal) 4.9E-324: only tokens near those limits need the
    // full conversion to know whether they are in range.
    constexpr std::size_t safe_magnitude = 290;
    if (is_real && (exponent_value > safe_magnitude || int_digits > safe_magnitude)) {
      double ignored = 0.0;
      if (!parse_real(token, ignored)) return fail_at(start, "syntax error", "real out of range");
    }
    if (!is_real) {
      std::int64_t ignored = 0;
      const char* first = token.data() + (token[0] == '+');
      const auto [ptr, ec] = std::from_chars(first, token.data() + token.size(), ignored);
      if (ec != std::errc() || ptr != token.data() + token.size()) return fail_at(start, "syntax error", "integer out of range");
    }
    return true;
  }

  bool convert_number(std::size_t start, bool is_real, Param& out) {
    const auto token = s_.substr(start, pos_ - start);
    if (is_real) {
      if (!parse_real(token, out.real)) return fail_at(start, "syntax error", "real out of range");
      return true;
    }
    const char* first = token.data();
    const char* last = token.data() + token.size();
    if (*first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, out.integer);
    if (ec != std::errc() || ptr != last) return fail_at(start, "syntax error", "integer out of range");
    out.real = static_cast<double>(out.integer);
    return true;
  }

  std::string_view s_;
  std::size_t pos_ = 0;
  std::string error_;
  std::string context_;
  std::uint64_t entity_id_ = 0;
  std::size_t entity_begin_ = 0;
};

}  // namespace

bool parse_real(std::string_view token, double& out) noexcept {
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (*first == '+') ++first;  // from_chars refuses a leading '+', strtod accepts it
  const auto [ptr, ec] = std::from_chars(first, last, out, std::chars_format::general);
  return ec == std::errc() && ptr == last;
}

const Record* ParsedInstance::find(std::string_view name) const noexcept {
  for (const auto& r : records)
    if (r.name == name) return &r;
  return nullptr;
}

const InstanceRecord* Part21File::find(std::uint64_t id) const noexcept {
  if (!dense_index_.empty()) {
    if (id >= dense_index_.size() || dense_index_[id] == no_instance) return nullptr;
    return &instances_[dense_index_[id]];
  }
  const auto it = sparse_index_.find(id);
  return it == sparse_index_.end() ? nullptr : &instances_[it->second];
}

Result<void> Part21File::build_index() {
  // Dense when the table costs at most a few times the instance list (4 bytes per id).
  const bool dense = max_id_ <= 4 * static_cast<std::uint64_t>(instances_.size()) + 1024;
  if (dense) dense_index_.assign(max_id_ + 1, no_instance);
  else sparse_index_.reserve(instances_.size());
  for (std::uint32_t k = 0; k < instances_.size(); ++k) {
    const auto id = instances_[k].id;
    std::uint32_t* slot = nullptr;
    if (dense) {
      slot = &dense_index_[id];
      if (*slot == no_instance) {
        *slot = k;
        continue;
      }
    } else {
      const auto [it, fresh] = sparse_index_.emplace(id, k);
      if (fresh) continue;
      slot = &it->second;
    }
    return fail(Errc::parse_error, "duplicate entity id #" + std::to_string(id) + " at " +
                                       line_column(bytes_, instances_[k].text.begin) + " (first at " +
                                       line_column(bytes_, instances_[*slot].text.begin) + ")");
  }
  if (instances_.size() >= no_instance) return fail(Errc::parse_error, "syntax error: more than 4 billion instances");
  return {};
}

std::string_view Part21File::type_name(const InstanceRecord& i) const noexcept {
  if (i.complex) return {};
  Reader r(bytes_, i.body.begin);
  return r.keyword();
}

std::string Part21File::position(std::size_t offset) const { return line_column(bytes_, offset); }

Result<Part21File> scan(std::string bytes) {
  Part21File file;
  file.bytes_ = std::move(bytes);
  const std::string_view s = file.bytes_;
  if (s.empty()) return fail(Errc::parse_error, "empty file: 0 bytes");
  {
    const std::size_t nl = s.find('\n');
    file.crlf_ = nl != std::string_view::npos && nl > 0 && s[nl - 1] == '\r';
  }
  Reader r(s);
  if (s.substr(0, 3) == "\xEF\xBB\xBF") r.set_pos(3);  // a UTF-8 byte order mark
  const auto parse_failure = [&]() { return fail(Errc::parse_error, r.error()); };
  if (!r.skip_blanks()) return parse_failure();
  if (r.at_end()) return fail(Errc::parse_error, "empty file: only blanks and comments");
  {
    const std::size_t start = r.pos();
    const auto magic = r.section_word();
    if (magic != "ISO-10303-21") {
      std::size_t printable = 0;
      for (std::size_t i = 0; i < std::min<std::size_t>(s.size(), 512); ++i) {
        const auto c = static_cast<unsigned char>(s[i]);
        printable += (c >= 0x20 && c < 0x7F) || is_blank(c);
      }
      const bool binary = printable * 10 < std::min<std::size_t>(s.size(), 512) * 9;
      return fail(Errc::parse_error, std::string("not a STEP file") +
                                         (binary ? " (binary data)" : "") + ": expected ISO-10303-21; at " +
                                         line_column(s, start));
    }
    if (!r.expect(';', "';' after ISO-10303-21")) return parse_failure();
  }
  // HEADER; record; ... ENDSEC;
  if (!r.skip_blanks()) return parse_failure();
  const std::size_t header_begin = r.pos();
  if (r.section_word() != "HEADER") {
    r.set_pos(header_begin);
    return fail(Errc::parse_error, (r.at_end() ? "truncated file: missing HEADER at " : "syntax error: expected HEADER; at ") +
                                       line_column(s, header_begin));
  }
  if (!r.expect(';', "';' after HEADER")) return parse_failure();
  r.set_context("in the HEADER section");
  for (;;) {
    if (!r.skip_blanks()) return parse_failure();
    if (r.at_end()) return fail(Errc::parse_error, "truncated file: missing ENDSEC of the HEADER section at " + line_column(s, header_begin));
    const std::size_t at = r.pos();
    if (r.section_word() == "ENDSEC") {
      if (!r.expect(';', "';' after ENDSEC")) return parse_failure();
      break;
    }
    r.set_pos(at);
    if (!r.record(nullptr) || !r.expect(';', "';' after a header entity")) return parse_failure();
  }
  file.header_ = {header_begin, r.pos()};
  r.set_context({});

  // DATA sections until END-ISO-10303-21;
  file.instances_.reserve(s.size() / 48);  // a typical instance is 40-120 bytes
  for (;;) {
    if (!r.skip_blanks()) return parse_failure();
    const std::size_t at = r.pos();
    if (r.at_end()) return fail(Errc::parse_error, "truncated file: missing END-ISO-10303-21 at " + line_column(s, at));
    const auto word = r.section_word();
    if (word == "END-ISO-10303-21") {
      if (!r.expect(';', "';' after END-ISO-10303-21")) return parse_failure();
      file.end_marker_end_ = r.pos();
      break;
    }
    if (word != "DATA") {
      r.set_pos(at);
      if (word == "ANCHOR" || word == "REFERENCE" || word == "SIGNATURE")
        return fail(Errc::parse_error, "syntax error at " + line_column(s, at) + ": unsupported section " + std::string(word));
      return fail(Errc::parse_error, "syntax error at " + line_column(s, at) + ": expected DATA or END-ISO-10303-21, found " +
                                         (word.empty() ? r.unexpected() : std::string(word)));
    }
    DataSection section;
    section.text.begin = at;
    if (!r.skip_blanks()) return parse_failure();
    if (r.peek() == '(') {  // Edition 3: DATA('name', ('schema'));
      r.set_context("in the DATA section parameters");
      if (!r.parameter(nullptr, 0)) return parse_failure();
      r.set_context({});
    }
    if (!r.expect(';', "';' after DATA")) return parse_failure();
    section.header_end = r.pos();
    const auto section_index = static_cast<std::uint32_t>(file.sections_.size());
    for (;;) {
      if (!r.skip_blanks()) return parse_failure();
      const std::size_t begin = r.pos();
      if (r.at_end())
        return fail(Errc::parse_error, "truncated file: missing ENDSEC of the DATA section at " + line_column(s, at));
      if (r.peek() == '#') {
        InstanceRecord inst;
        inst.section = section_index;
        if (!r.instance_name(inst.id)) return parse_failure();
        r.set_entity(inst.id, begin);
        if (!r.expect('=', "'=' after the entity id")) return parse_failure();
        if (!r.skip_blanks()) return parse_failure();
        inst.body.begin = r.pos();
        bool is_complex = false;
        if (!r.instance_body(nullptr, is_complex)) return parse_failure();
        r.set_entity(0, 0);
        inst.complex = is_complex;
        inst.body.end = r.pos() - 1;
        inst.text = {begin, r.pos()};
        file.max_id_ = std::max(file.max_id_, inst.id);
        file.instances_.push_back(inst);
        continue;
      }
      const auto end_word = r.section_word();
      if (end_word == "ENDSEC") {
        section.endsec_begin = begin;
        if (!r.expect(';', "';' after ENDSEC")) return parse_failure();
        section.text.end = r.pos();
        break;
      }
      r.set_pos(begin);
      return fail(Errc::parse_error, "syntax error at " + line_column(s, begin) + ": expected an entity instance '#' or ENDSEC, found " +
                                         (end_word.empty() ? r.unexpected() : std::string(end_word)));
    }
    file.sections_.push_back(section);
  }
  if (file.sections_.empty()) return fail(Errc::parse_error, "syntax error: no DATA section");
  if (auto indexed = file.build_index(); !indexed) return Unexpected(indexed.error());
  return file;
}

Result<std::string> read_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) return fail(Errc::io_error, "no such file: " + path.string());
  if (std::filesystem::is_directory(status)) return fail(Errc::io_error, "is a directory, not a file: " + path.string());
  // Opened without blocking and checked on the descriptor: a FIFO (or a device) would block a
  // reading open or read forever, and the path may have changed since the status above.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return fail(Errc::io_error, "cannot open " + path.string() + ": " + std::strerror(errno));
  struct Closer { int fd; ~Closer() { ::close(fd); } } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) return fail(Errc::io_error, "cannot read the size of " + path.string() + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) return fail(Errc::io_error, "not a regular file (a FIFO, socket or device): " + path.string());
  std::string bytes(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return fail(Errc::io_error, "cannot read " + path.string() + ": " + std::strerror(errno));
    if (n == 0) return fail(Errc::io_error, "cannot read " + path.string() + " (short read)");
    got += static_cast<std::size_t>(n);
  }
  return bytes;
}

Result<Part21File> scan_file(const std::filesystem::path& path) {
  auto bytes = read_bytes(path);
  if (!bytes) return Unexpected(std::move(bytes).error());
  auto file = scan(std::move(*bytes));
  if (!file) return fail(file.error().code, path.filename().string() + ": " + file.error().message);
  return file;
}

Result<std::uint64_t> scan_instance_text(std::string_view text) {
  Reader r(text);
  if (!r.skip_blanks()) return fail(Errc::parse_error, r.error());
  if (r.peek() != '#') return fail(Errc::parse_error, "syntax error: an instance text must start with '#'");
  std::uint64_t id = 0;
  bool is_complex = false;
  if (!r.instance_name(id) || !r.expect('=', "'=' after the entity id") || !r.instance_body(nullptr, is_complex) ||
      !r.skip_blanks())
    return fail(Errc::parse_error, r.error());
  if (!r.at_end()) return fail(Errc::parse_error, "syntax error: text after the instance's ';'");
  return id;
}

Result<ParsedInstance> parse_instance(const Part21File& file, const InstanceRecord& instance) {
  Reader r(file.bytes(), instance.body.begin);
  r.set_entity(instance.id, instance.text.begin);
  ParsedInstance out;
  out.id = instance.id;
  bool is_complex = false;
  if (!r.instance_body(&out, is_complex)) return fail(Errc::parse_error, r.error());
  out.complex = is_complex;
  return out;
}

}  // namespace knotmark::step
