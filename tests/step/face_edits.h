#pragma once
// Edits of a Part 21 text for the face-verdict tests (library and CLI): move one plane along its
// normal, delete one face from its shell, renumber every entity. Written for files whose
// instances start a line ("#12 = ...;" or "#12=...;") and carry no ';' inside geometric strings.

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <regex>
#include <stdexcept>
#include <string>

namespace knotmark::test {

struct Span {
  std::size_t begin = 0, end = 0;  ///< [begin, end) covers "#id = ... ;"
};

/// The instance #id of `text`. Throws std::runtime_error when there is none.
inline Span instance(const std::string& text, std::uint64_t id) {
  const std::string head = "#" + std::to_string(id);
  for (std::size_t at = text.find(head); at != std::string::npos; at = text.find(head, at + 1)) {
    if (at > 0 && text[at - 1] != '\n' && text[at - 1] != '\r') continue;
    std::size_t k = at + head.size();
    while (k < text.size() && (text[k] == ' ' || text[k] == '\t')) ++k;
    if (k >= text.size() || text[k] != '=') continue;
    return {at, text.find(';', k) + 1};
  }
  throw std::runtime_error("no instance #" + std::to_string(id));
}

/// The #ids referenced by an instance, in order.
inline std::vector<std::uint64_t> references(const std::string& text, Span s) {
  const std::string body = text.substr(s.begin, s.end - s.begin);
  std::vector<std::uint64_t> out;
  const std::regex ref("#([0-9]+)");
  bool first = true;  // the instance's own id
  for (auto it = std::sregex_iterator(body.begin(), body.end(), ref); it != std::sregex_iterator(); ++it) {
    if (first) { first = false; continue; }
    out.push_back(std::stoull((*it)[1]));
  }
  return out;
}

inline std::uint64_t max_id(const std::string& text) {
  std::uint64_t top = 0;
  const std::regex ref("#([0-9]+)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), ref); it != std::sregex_iterator(); ++it)
    top = std::max<std::uint64_t>(top, std::stoull((*it)[1]));
  return top;
}

/// Inserts instances just before the DATA section's ENDSEC.
inline void append_instance(std::string& text, const std::string& instance_text) {
  const std::size_t data = text.find("DATA;");
  const std::size_t end = text.find("ENDSEC;", data);
  if (data == std::string::npos || end == std::string::npos) throw std::runtime_error("no DATA section");
  text.insert(end, instance_text + "\n");
}

/// Replaces the reference #from by #to inside the instance at `s` (its own id untouched).
inline void replace_reference(std::string& text, Span s, std::uint64_t from, std::uint64_t to) {
  std::string body = text.substr(s.begin, s.end - s.begin);
  const std::size_t open = body.find('(');
  const std::string tail = std::regex_replace(body.substr(open), std::regex("#" + std::to_string(from) + "(?![0-9])"),
                                              "#" + std::to_string(to));
  text.replace(s.begin, s.end - s.begin, body.substr(0, open) + tail);
}

/// The PLANE #plane moved by `distance` along `normal`: its AXIS2_PLACEMENT_3D gets a new
/// CARTESIAN_POINT (so that no other user of the old point moves).
inline std::string move_plane(std::string text, std::uint64_t plane, const std::array<double, 3>& normal,
                              double distance) {
  const Span p = instance(text, plane);
  if (text.substr(p.begin, p.end - p.begin).find("PLANE") == std::string::npos)
    throw std::runtime_error("#" + std::to_string(plane) + " is no PLANE");
  const Span placement = instance(text, references(text, p).at(0));
  const std::uint64_t point = references(text, placement).at(0);
  const Span pt = instance(text, point);
  const std::string body = text.substr(pt.begin, pt.end - pt.begin);
  std::smatch m;
  const std::regex xyz(R"(\(\s*([-+0-9.EeDd]+)\s*,\s*([-+0-9.EeDd]+)\s*,\s*([-+0-9.EeDd]+)\s*\))");
  if (!std::regex_search(body, m, xyz)) throw std::runtime_error("cannot read " + body);
  const std::uint64_t fresh = max_id(text) + 1;
  char line[256];
  std::snprintf(line, sizeof line, "#%llu = CARTESIAN_POINT('',(%.17E,%.17E,%.17E));", static_cast<unsigned long long>(fresh),
                std::stod(m[1]) + distance * normal[0], std::stod(m[2]) + distance * normal[1],
                std::stod(m[3]) + distance * normal[2]);
  replace_reference(text, placement, point, fresh);
  append_instance(text, line);
  return text;
}

/// The ADVANCED_FACE on surface #surface removed from its shell (the face instance stays, unused).
/// Returns the face's #id through `face`.
inline std::string delete_face_on(std::string text, std::uint64_t surface, std::uint64_t* face = nullptr) {
  const std::regex advanced("(^|\\n)#([0-9]+)\\s*=\\s*ADVANCED_FACE\\s*\\([^;]*#" + std::to_string(surface) +
                            "\\s*,\\s*\\.[TF]\\.\\s*\\)\\s*;");
  std::smatch m;
  if (!std::regex_search(text, m, advanced)) throw std::runtime_error("no face on #" + std::to_string(surface));
  const std::uint64_t id = std::stoull(m[2]);
  if (face) *face = id;
  const std::regex shell("(^|\\n)#([0-9]+)\\s*=\\s*(CLOSED_SHELL|OPEN_SHELL)\\s*\\([^;]*#" + std::to_string(id) +
                         "(?![0-9])[^;]*;");
  if (!std::regex_search(text, m, shell)) throw std::runtime_error("no shell holds #" + std::to_string(id));
  const std::size_t begin = std::size_t(m.position(0)), length = std::size_t(m.length(0));
  std::string body = text.substr(begin, length);
  body = std::regex_replace(body, std::regex("#" + std::to_string(id) + "(?![0-9])\\s*,\\s*"), "", std::regex_constants::format_first_only);
  body = std::regex_replace(body, std::regex(",\\s*#" + std::to_string(id) + "(?![0-9])"), "", std::regex_constants::format_first_only);
  text.replace(begin, length, body);
  return text;
}

/// Every #id shifted by `offset` and the DATA instances in reverse order: the same model under
/// other entity numbers and another entity order.
inline std::string renumber_and_reverse(const std::string& text, std::uint64_t offset) {
  const std::size_t data = text.find("DATA;") + 5;
  const std::size_t end = text.find("ENDSEC;", data);
  std::string section = text.substr(data, end - data);
  std::string shifted;
  const std::regex ref("#([0-9]+)");
  auto last = section.cbegin();
  for (auto it = std::sregex_iterator(section.begin(), section.end(), ref); it != std::sregex_iterator(); ++it) {
    shifted.append(last, section.cbegin() + (*it).position(0));
    shifted += "#" + std::to_string(std::stoull((*it)[1]) + offset);
    last = section.cbegin() + (*it).position(0) + (*it).length(0);
  }
  shifted.append(last, section.cend());
  std::vector<std::string> instances;
  std::size_t at = 0;
  while (true) {
    const std::size_t semi = shifted.find(';', at);
    if (semi == std::string::npos) break;
    std::string one = shifted.substr(at, semi + 1 - at);
    one.erase(0, one.find_first_not_of(" \t\r\n"));
    if (!one.empty()) instances.push_back(one);
    at = semi + 1;
  }
  std::reverse(instances.begin(), instances.end());
  std::string out = text.substr(0, data) + "\n";
  for (const std::string& s : instances) out += s + "\n";
  return out + text.substr(end);
}

/// Every real of the DATA section (a token with a decimal point, outside #ids and strings' first
/// character) written again with `digits` significant digits: a re-export with fewer digits.
inline std::string round_reals(const std::string& text, int digits) {
  const std::size_t data = text.find("DATA;");
  const std::string head = text.substr(0, data);
  const std::string body = text.substr(data);
  const std::regex real("(^|[^#A-Za-z0-9_.'])([-+]?[0-9]+\\.[0-9]*(?:[Ee][-+]?[0-9]+)?)");
  std::string out;
  auto last = body.cbegin();
  for (auto it = std::sregex_iterator(body.begin(), body.end(), real); it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    out.append(last, body.cbegin() + m.position(2));
    char number[64];
    std::snprintf(number, sizeof number, "%.*E", digits - 1, std::stod(m[2]));
    out += number;
    last = body.cbegin() + m.position(2) + m.length(2);
  }
  out.append(last, body.cend());
  return head + out;
}

}  // namespace knotmark::test
