#pragma once
// Attacks on a marked STEP file (issue 7, robustness): each reads the marked file (and, where it
// needs it, the original), changes it the way a recipient's tools or a deliberate attacker would,
// and writes the attacked copy. Text attacks work on the Part 21 bytes through the scanner
// (step/part21.h); shape attacks go through OCCT and write with 17 significant digits unless the
// attack is the writer itself.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "knotmark/result.h"

namespace knotmark::robust {

namespace fs = std::filesystem;

/// What an attack needs: the marked file, the original it was marked from (same ids in splice
/// mode), and a seed for the attacks that choose at random.
struct AttackInput {
  fs::path marked;
  fs::path original;
  std::uint64_t seed = 1;
};

/// Writes the attacked copy to `out`. Errors: io_error, parse_error, internal (OCCT failed).
using AttackFn = Result<void> (*)(const AttackInput& in, const fs::path& out);

struct Attack {
  std::string id;           ///< short, for tables and test names ("renumber", "round8", ...)
  std::string description;  ///< one line for docs/ROBUSTNESS.md
  AttackFn apply;
};

/// Every geometry and text attack of issue 7, in table order. The key and cover controls (wrong
/// key, unmarked file, another cover) need no attacked file and are run by the trial itself.
const std::vector<Attack>& all_attacks();
/// nullptr if unknown.
const Attack* find_attack(const std::string& id);

/// A generated assembly for the tests: the shape of `part` instanced `copies` times in a new XDE
/// assembly, each copy under another rotation and translation (one shared part, located
/// components), written with 17 digits. Errors: as the attacks.
Result<void> write_instanced(const fs::path& part, const fs::path& out, int copies);

// Text transforms, exposed for the unit tests.

/// Every `#N` (ids and references, outside strings and comments) replaced by map(N).
/// Errors: parse_error.
Result<std::string> renumber_text(const std::string& bytes, std::uint64_t seed);
/// Instances of each DATA section in reverse order; ids kept. Errors: parse_error.
Result<std::string> reverse_text(const std::string& bytes);
/// Every REAL token (outside strings and comments) rounded to `digits` significant digits.
Result<std::string> round_reals_text(const std::string& bytes, int digits);

}  // namespace knotmark::robust
