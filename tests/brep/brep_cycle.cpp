#include "brep_cycle.h"

#include <gtest/gtest.h>

#include <BRepPrimAPI_MakeBox.hxx>
#include <BRep_Builder.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Iterator.hxx>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <random>
#include <vector>

#include "support/step_io.h"
#include "support/temp_dir.h"

namespace knotmark::test {

TopoDS_Shape plain_box() { return BRepPrimAPI_MakeBox(10, 20, 30).Shape(); }

TopoDS_Shape reversed_compound(const TopoDS_Shape& compound) {
  std::vector<TopoDS_Shape> children;
  for (TopoDS_Iterator it(compound); it.More(); it.Next()) children.push_back(it.Value());
  TopoDS_Compound c;
  BRep_Builder b;
  b.MakeCompound(c);
  for (auto it = children.rbegin(); it != children.rend(); ++it) b.Add(c, *it);
  return c;
}

namespace {

void compare(const std::vector<SlotReading>& got, const std::vector<std::uint32_t>& want, std::size_t& erasures,
             std::size_t& errors, const char* where) {
  ASSERT_EQ(got.size(), want.size()) << where;
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (!got[i].symbol) {
      ++erasures;
      ADD_FAILURE() << where << ": slot " << i << " erased (" << to_string(got[i].erasure)
                    << ", offset " << got[i].offset_rel << ", residual " << got[i].residual << ")";
    } else if (*got[i].symbol != want[i]) {
      ++errors;
      ADD_FAILURE() << where << ": slot " << i << " read " << *got[i].symbol << ", wrote " << want[i];
    }
  }
}

}  // namespace

CycleResult run_cycle(const TopoDS_Shape& input, const std::string& name, std::uint32_t seed, bool strict) {
  CycleResult out;
  SCOPED_TRACE("seed " + std::to_string(seed) + " (" + name + ")");
  std::cout << "[cycle] " << name << " seed " << seed << "\n";
  TopoDS_Shape shape = input;
  auto sv = survey(shape);
  EXPECT_TRUE(sv) << (sv ? "" : sv.error().message);
  if (!sv) return out;
  out.surface_slots = sv->surface_slots;
  out.curve_slots = sv->curve_slots;
  if (sv->slots() == 0) return out;
  const CoverRecord record = sv->record;
  auto cover = deep_copy(shape);
  EXPECT_TRUE(cover);
  if (!cover) return out;

  const OffsetCode code;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint32_t> dist(0, (1u << code.bits) - 1);
  std::vector<std::uint32_t> symbols(sv->slots());
  for (auto& s : symbols) s = dist(rng);

  const auto t0 = std::chrono::steady_clock::now();
  auto report = embed(shape, symbols, code);
  out.mark_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(report) << (report ? "" : report.error().message);
  if (!report) return out;
  out.pcurves_rewritten = report->pcurves_rewritten;

  auto check = check_mark(*cover, shape);
  EXPECT_TRUE(check) << (check ? "" : check.error().message);
  if (check) {
    out.check = *check;
    std::cout << "[cycle] " << name << ": " << sv->slots() << " slots (" << sv->surface_slots << " surface, "
              << sv->curve_slots << " curve), " << report->pcurves_rewritten << " pcurves, "
              << check->summary() << "\n";
    if (strict) {
      EXPECT_TRUE(check->passed()) << check->summary();
    } else {
      EXPECT_TRUE(check->geometry_passed()) << check->summary();
    }
  }

  auto memory = extract(record, shape, code);
  EXPECT_TRUE(memory) << (memory ? "" : memory.error().message);
  if (memory) compare(*memory, symbols, out.erasures_memory, out.errors_memory, "in memory");

  const test_support::TempDir folder("knotmark-brep-");
  const auto path = (folder / (name + "_" + std::to_string(seed) + ".step")).string();
  EXPECT_TRUE(test_support::write_step_exact(shape, path)) << path;
  const TopoDS_Shape reread = test_support::read_step(path);
  out.reread_ok = !reread.IsNull();
  EXPECT_TRUE(out.reread_ok);
  if (!out.reread_ok) return out;
  // The geometry must also survive the re-read (topology may differ: the reader heals).
  auto recheck = check_mark(*cover, reread);
  EXPECT_TRUE(recheck) << (recheck ? "" : recheck.error().message);
  if (recheck) {
    out.reread_check = *recheck;
    std::cout << "[cycle] " << name << " after re-read: " << recheck->summary() << "\n";
    EXPECT_LE(recheck->max_eval_deviation_rel, 1e-12);
    EXPECT_LE(recheck->max_projection_deviation_rel, 1e-12);
  }
  auto again = extract(record, reread, code);
  EXPECT_TRUE(again) << (again ? "" : again.error().message);
  if (again) compare(*again, symbols, out.erasures_reread, out.errors_reread, "after STEP re-read");
  return out;
}

}  // namespace knotmark::test
