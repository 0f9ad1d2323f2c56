// The app tests' shared checks and edits (shape_edits.h).
#include "shape_edits.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <regex>
#include <stdexcept>

#include "knotmark/brep.h"
#include "step/face_edits.h"
#include "step/occt_reader.h"
#include "support/same_shape.h"

namespace knotmark::testing {

namespace fs = std::filesystem;

void expect_same_shape(const fs::path& original, const fs::path& marked, double tolerance_raise) {
  test_support::expect_same_shape(original, marked, {.tolerance_raise = tolerance_raise});
}

std::string move_one_pole(std::string text, std::uint64_t surface, double distance) {
  const test::Span s = test::instance(text, surface);
  const std::vector<std::uint64_t> refs = test::references(text, s);
  std::vector<std::uint64_t> poles;
  for (std::uint64_t r : refs) {
    const test::Span p = test::instance(text, r);
    if (text.substr(p.begin, p.end - p.begin).find("CARTESIAN_POINT") != std::string::npos) poles.push_back(r);
  }
  if (poles.empty()) throw std::runtime_error("#" + std::to_string(surface) + " has no control points");
  const std::uint64_t point = poles[poles.size() / 2];
  const test::Span pt = test::instance(text, point);
  const std::string body = text.substr(pt.begin, pt.end - pt.begin);
  std::smatch m;
  const std::regex xyz(R"(\(\s*([-+0-9.EeDd]+)\s*,\s*([-+0-9.EeDd]+)\s*,\s*([-+0-9.EeDd]+)\s*\))");
  if (!std::regex_search(body, m, xyz)) throw std::runtime_error("cannot read " + body);
  const std::uint64_t fresh = test::max_id(text) + 1;
  char line[256];
  std::snprintf(line, sizeof line, "#%llu = CARTESIAN_POINT('',(%.17E,%.17E,%.17E));",
                static_cast<unsigned long long>(fresh), std::stod(m[1]) + distance, std::stod(m[2]), std::stod(m[3]));
  test::replace_reference(text, test::instance(text, surface), point, fresh);
  test::append_instance(text, line);
  return text;
}

}  // namespace knotmark::testing
