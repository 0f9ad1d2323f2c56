// The fast subset of the robustness table (issue 7): a generated B-spline duct and one small
// corpus file, marked once each, then the attacks the mark must survive and the controls that
// must find no valid mark. The whole table: tests/robustness/run_robustness.sh.
#include <gtest/gtest.h>

#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>

#include <cstdlib>
#include <memory>
#include <random>
#include <set>

#include <unistd.h>

#include "attacks.h"
#include "brep/similarity.h"
#include "knotmark/registry.h"
#include "step/part21.h"
#include "trial.h"

namespace knotmark::robust {
namespace {

/// A small corpus file with room for the 16-byte message at the default robustness (measured:
/// see docs/ROBUSTNESS.md), marked and attacked in a few seconds.
constexpr const char* corpus_cover = "occt__trj8_as1-tu-214.stp";

/// This process's scratch folder, removed at exit.
fs::path scratch() {
  struct Folder {
    fs::path path = fs::temp_directory_path() / ("knotmark-robustness-" + std::to_string(::getpid()));
    Folder() { fs::create_directories(path); }
    ~Folder() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Folder folder;
  return folder.path;
}

fs::path generated_model(const std::string& name, int sides) {
  const fs::path path = scratch() / name;
  if (!fs::exists(path)) {
    // sides 0: the generator's default model (60 slots, room for 35 bytes).
    const std::string command = std::string("'") + KNOTMARK_SAMPLE_MODEL + "' '" + path.string() + "'" +
                                (sides > 0 ? " --sides " + std::to_string(sides) : std::string()) + " > /dev/null";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
  }
  return path;
}

/// Covers are marked once per test binary run (each CTest entry is its own process, so each
/// test marks only the cover it needs).
const MarkedCover* marked(const std::string& which) {
  static std::map<std::string, std::unique_ptr<MarkedCover>> cache;
  if (auto it = cache.find(which); it != cache.end()) return it->second.get();
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  fs::path original;
  if (which == "sample") {
    original = generated_model("sample.step", 0);
  } else {
    original = fs::path(KNOTMARK_CORPUS_DIR) / which;
    if (!fs::exists(original)) return nullptr;
  }
  auto mark = mark_cover(original, scratch());
  EXPECT_TRUE(mark) << (mark ? "" : mark.error().message);
  if (!mark) return nullptr;
  return (cache[which] = std::make_unique<MarkedCover>(std::move(*mark))).get();
}

void expect_survives(const std::string& cover, const std::string& attack, double max_slot_error_rate) {
  const MarkedCover* mark = marked(cover);
  if (!mark) GTEST_SKIP() << cover << " not available";
  const Outcome o = run_attack(*mark, attack, scratch());
  SCOPED_TRACE(to_tsv(o));
  ASSERT_TRUE(o.applied) << o.note;
  ASSERT_TRUE(o.readable) << o.note;
  EXPECT_TRUE(o.recovered);
  EXPECT_FALSE(o.wrong_payload);
  EXPECT_LE(o.slot_error_rate(), max_slot_error_rate);
}

/// The attack defeats the mark, and cleanly: no payload at all, never a wrong one.
void expect_no_valid_mark(const Outcome& o) {
  SCOPED_TRACE(to_tsv(o));
  EXPECT_FALSE(o.recovered);
  EXPECT_FALSE(o.wrong_payload);
}

// Given a marked duct, When its ids are renumbered, Then every slot still reads (nothing in the
// mark depends on ids).
TEST(RobustnessSample, SurvivesRenumbering) { expect_survives("sample", "renumber", 0.0); }
TEST(RobustnessSample, SurvivesOrderReversal) { expect_survives("sample", "reverse", 0.0); }
TEST(RobustnessSample, Survives17DigitReexport) { expect_survives("sample", "reexport17", 0.0); }
// Rounding: fit_map's tolerance follows the digits the file carries (fit_tolerance), so 10 and 8
// digits still read; the looser fit must not let a wrong payload through.
TEST(RobustnessSample, Survives10DigitRounding) { expect_survives("sample", "round10", 0.0); }
TEST(RobustnessSample, Survives8DigitRounding) { expect_survives("sample", "round8", 0.25); }
TEST(RobustnessSample, SurvivesNewAssembly) { expect_survives("sample", "assembly", 0.0); }
// Given a marked duct, When the whole model is rotated, moved and scaled mm -> inch, Then
// registration (a similarity fitted to pairs of nets, match.cpp) pairs every net again and every
// slot reads: knots and weights are untouched by a similarity.
TEST(RobustnessSample, SurvivesSimilarity) { expect_survives("sample", "similarity", 0.0); }

// 6 digits move poles by up to 5e-7 of a coordinate, inside the sample-pole matching tolerance
// (1e-5 of the model size), and knots by less than a sixteenth of a bin on this duct.
TEST(RobustnessSample, Survives6DigitRounding) { expect_survives("sample", "round6", 0.25); }

// Given a registry that knows the duct and another model, When the marked duct is moved and
// rescaled (no fingerprint survives), Then the structure keys rank its cover first and the mark
// reads from the registry's record alone.
TEST(RobustnessSample, RegistryFindsTheCoverOfAMovedSuspect) {
  const MarkedCover* mark = marked("sample");
  ASSERT_TRUE(mark);
  auto other = read_cover(generated_model("other.step", 5));
  ASSERT_TRUE(other) << other.error().message;
  const fs::path db = scratch() / "registry.db";
  auto registry = Registry::open(db);
  ASSERT_TRUE(registry) << registry.error().message;
  ASSERT_TRUE(registry->add_cover(other->fingerprint, other->source_name, other->source_hash, other->record));
  auto id = registry->add_cover(mark->cover.fingerprint, mark->cover.source_name, mark->cover.source_hash,
                                mark->cover.record);
  ASSERT_TRUE(id) << id.error().message;
  const fs::path moved = scratch() / "moved-sample.step";
  ASSERT_TRUE(find_attack("similarity")->apply({mark->marked, mark->original, 1}, moved));
  auto suspect = Suspect::read(moved);
  ASSERT_TRUE(suspect) << suspect.error().message;
  auto by_print = registry->find_covers(suspect->fingerprints());
  ASSERT_TRUE(by_print);
  EXPECT_TRUE(by_print->empty()) << "a moved model shares no fingerprint";
  auto by_structure = registry->find_covers_by_structure(suspect->structure_keys());
  ASSERT_TRUE(by_structure) << by_structure.error().message;
  ASSERT_FALSE(by_structure->empty());
  EXPECT_EQ(by_structure->front().cover_id, *id);
  EXPECT_EQ(by_structure->front().shared_primitives, mark->cover.record.primitives.size());
  auto entry = registry->cover(by_structure->front().cover_id);
  ASSERT_TRUE(entry) << entry.error().message;
  const Cover cover{entry->record, entry->fingerprint, entry->source_name, entry->source_hash};
  auto extraction = extract(*suspect, cover, trial_key(1));
  ASSERT_TRUE(extraction) << extraction.error().message;
  EXPECT_EQ(std::string(extraction->decoded.payload.begin(), extraction->decoded.payload.end()), trial_message);
  auto wrong = extract(*suspect, cover, trial_key(2));
  EXPECT_FALSE(wrong) << "another key finds no mark in the moved file either";
}

TEST(RobustnessSample, WrongKeyFindsNoMark) {
  const MarkedCover* mark = marked("sample");
  ASSERT_TRUE(mark);
  const Outcome o = run_control(*mark, "wrong_key");
  EXPECT_EQ(o.slot_error_rate(), 0.0) << "the slots read; only the key is wrong";
  expect_no_valid_mark(o);
}

TEST(RobustnessSample, UnmarkedFileFindsNoMark) {
  const MarkedCover* mark = marked("sample");
  ASSERT_TRUE(mark);
  const Outcome o = run_control(*mark, "unmarked");
  EXPECT_EQ(o.erased, o.slots) << "every slot of the original reads as unchanged";
  expect_no_valid_mark(o);
}

TEST(RobustnessSample, AnotherCoverFindsNoMark) {
  const MarkedCover* mark = marked("sample");
  ASSERT_TRUE(mark);
  auto other = read_cover(generated_model("other.step", 5));
  ASSERT_TRUE(other) << other.error().message;
  expect_no_valid_mark(run_control(*mark, "other_cover", &*other));
}

// One real file (an assembly of 9 products from Unigraphics), marked once for the whole test:
// the transforms the mark must survive without losing a slot (the similarity too: an assembly
// of 9 products moved and rescaled as a whole is not survived: see the next test), and the wrong key.
TEST(RobustnessCorpus, SurvivesIdsOrderAndExactReexportRejectsWrongKey) {
  const MarkedCover* mark = marked(corpus_cover);
  if (!mark) GTEST_SKIP() << corpus_cover << " not available";
  for (const char* attack : {"renumber", "reverse", "reexport17", "assembly"}) {
    SCOPED_TRACE(attack);
    expect_survives(corpus_cover, attack, 0.0);
  }
  expect_no_valid_mark(run_control(*mark, "wrong_key"));
}

// A single part moved and rescaled mm -> inch reads again (registration, match.cpp). Parts with
// symmetries (occt__trj2_io1: many rotations map it onto itself) and assemblies of symmetric
// instances are ambiguous to geometry: they may give no valid mark, but never a wrong payload.
TEST(RobustnessCorpus, SurvivesSimilarityOfAPartAndNeverMisreadsASymmetricOne) {
  expect_survives("occt__bug24595_281390.stp", "similarity", 0.25);
  for (const char* cover : {"occt__trj2_io1-ca-214.stp", corpus_cover}) {
    const MarkedCover* mark = marked(cover);
    if (!mark) continue;
    const Outcome o = run_attack(*mark, "similarity", scratch());
    SCOPED_TRACE(to_tsv(o));
    ASSERT_TRUE(o.applied && o.readable) << o.note;
    EXPECT_FALSE(o.wrong_payload);
    if (!o.recovered) expect_no_valid_mark(o);
  }
}

// The text transforms themselves: a renumbered file is a valid file with ids exactly 1..N, and
// rounding leaves no REAL with more digits than asked.
TEST(RobustnessText, RenumberIsABijectionOntoOneToN) {
  const std::string text = "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#10=A('#3 is text',#20,(#30,1.5));\n"
                           "#20=B(#10,/* #99 */ .T.);\n#30=C('x');\nENDSEC;\nEND-ISO-10303-21;\n";
  auto renumbered = renumber_text(text, 7);
  ASSERT_TRUE(renumbered) << renumbered.error().message;
  auto scanned = step::scan(*renumbered);
  ASSERT_TRUE(scanned) << scanned.error().message;
  std::set<std::uint64_t> ids;
  for (const auto& i : scanned->instances()) ids.insert(i.id);
  EXPECT_EQ(ids, (std::set<std::uint64_t>{1, 2, 3}));
  EXPECT_NE(renumbered->find("'#3 is text'"), std::string::npos) << "strings are not references";
  EXPECT_NE(renumbered->find("/* #99 */"), std::string::npos) << "comments are not references";
  EXPECT_FALSE(renumber_text("ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=A(#2);\nENDSEC;\nEND-ISO-10303-21;\n", 1))
      << "a dangling reference is an error";
}

TEST(RobustnessText, RoundingKeepsDigitsAndIntegers) {
  const std::string text = "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=A(0.123456789012345,-2.5E-07,3,'1.23456789');\n"
                           "ENDSEC;\nEND-ISO-10303-21;\n";
  auto rounded = round_reals_text(text, 6);
  ASSERT_TRUE(rounded) << rounded.error().message;
  EXPECT_NE(rounded->find("1.23457E-01,-2.50000E-07,3,'1.23456789'"), std::string::npos) << *rounded;
}

// Horn's fit recovers a random similarity from exact point pairs, and refuses points on a line.
TEST(RobustnessSimilarity, FitRecoversARandomSimilarity) {
  const unsigned seed = 20261212;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    // A random rotation from a random unit quaternion.
    double q[4] = {u(rng), u(rng), u(rng), u(rng)};
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (double& x : q) x /= n;
    const auto [w, x, y, z] = q;
    brep::Similarity truth;
    truth.rotation = {{{w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)},
                       {2 * (y * x + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)},
                       {2 * (z * x - w * y), 2 * (z * y + w * x), w * w - x * x - y * y + z * z}}};
    truth.scale = std::exp(3.0 * u(rng));
    truth.shift = {100 * u(rng), 100 * u(rng), 100 * u(rng)};
    std::vector<brep::Point3> from, to;
    for (int k = 0; k < 8; ++k) {
      from.push_back({50 * u(rng), 50 * u(rng), 50 * u(rng)});
      to.push_back(truth.apply(from.back()));
    }
    auto fit = brep::fit_similarity(from, to);
    ASSERT_TRUE(fit);
    EXPECT_NEAR(fit->scale, truth.scale, 1e-12 * truth.scale);
    EXPECT_LE(brep::max_deviation(*fit, from, to), 1e-9 * truth.scale * 50);
    const auto back = fit->inverse();
    EXPECT_LE(brep::max_deviation(back, to, from), 1e-9 * 50);
  }
  const std::vector<brep::Point3> line{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  EXPECT_FALSE(brep::fit_similarity(line, line)) << "points on a line leave the rotation open";
}

// The digits a value set carries, as fit_tolerance sees them.
TEST(RobustnessRounding, CarriedDigitsAndTolerance) {
  EXPECT_EQ(carried_digits(std::vector<double>{0.0, 1.0, 0.5}), 1);
  EXPECT_EQ(carried_digits(std::vector<double>{0.12345678, 3.0, 1.5e-3}), 8);
  EXPECT_EQ(carried_digits(std::vector<double>{1.0 / 3.0}), 16);
  const KnotVector k{3, {0.0, 0.5, 1.0}, {4, 1, 4}};
  EXPECT_EQ(fit_tolerance(k, std::vector<double>{1, 1, 1, 1, 1}, 17), default_fit_tolerance);
  EXPECT_NEAR(fit_tolerance(k, std::vector<double>{1, 1, 1, 1, 1}, 8), 2 * 0.5e-7, 1e-15)
      << "weights near 1 with 8 digits: half a unit in the 8th digit is 5e-8, doubled";
}

}  // namespace
}  // namespace knotmark::robust
