// The decisions of a discovery, printed so that two builds can be compared with diff (the
// regression proof of a change that must make discovery cheaper without changing a verdict):
// the slots in order, every skipped primitive with its reason in order, and digests of the
// whole record (knots, weights, fingerprints, orientations, anchors, face prints) of both the
// plain survey of the shape and the pipeline's cover (after the splice filter).
//
// Usage: knotmark-survey-dump FILE [REPEATS]   (REPEATS > 1 runs the survey again, for profiling;
// the seconds of each survey go to stderr)

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <vector>

#include <IFSelect_ReturnStatus.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Reader.hxx>
#include <TopoDS_Shape.hxx>

#include "knotmark/brep.h"
#include "knotmark/knotmark.h"
#include "knotmark/registry.h"

namespace {

/// FNV-1a: a digest for "did anything change" between two builds, not a security property.
std::uint64_t fnv1a(std::span<const std::uint8_t> bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::uint8_t b : bytes) {
    h ^= b;
    h *= 1099511628211ull;
  }
  return h;
}

const char* slot_kind(knotmark::SlotKind k) {
  switch (k) {
    case knotmark::SlotKind::surface_u: return "u";
    case knotmark::SlotKind::surface_v: return "v";
    case knotmark::SlotKind::curve: return "c";
  }
  return "?";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: %s FILE [REPEATS]\n", argv[0]);
    return 1;
  }
  const int repeats = argc == 3 ? std::max(1, std::atoi(argv[2])) : 1;
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  STEPControl_Controller::Init();
  STEPControl_Reader reader;
  if (reader.ReadFile(argv[1]) != IFSelect_RetDone) return 2;
  reader.TransferRoots();
  const TopoDS_Shape shape = reader.OneShape();

  knotmark::Result<knotmark::Survey> survey = knotmark::fail(knotmark::Errc::internal, "not run");
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    survey = knotmark::survey(shape);
    std::fprintf(stderr, "survey %.3f s\n",
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  if (!survey) {
    std::printf("survey error: %s\n", survey.error().message.c_str());
    return 0;
  }
  const knotmark::CoverRecord& record = survey->record;
  std::printf("model_size %.17g\nprimitives %zu\nslots %zu (%zu surface, %zu curve):", record.model_size,
              record.primitives.size(), record.slots.size(), survey->surface_slots, survey->curve_slots);
  for (const knotmark::SlotRecord& s : record.slots) std::printf(" %s%zu", slot_kind(s.kind), s.primitive);
  std::printf("\nskipped %zu\n", survey->skipped.size());
  for (const knotmark::SkippedPrimitive& s : survey->skipped)
    std::printf("  %s: %s\n", s.what.c_str(), knotmark::to_string(s.reason));
  std::printf("survey record digest %016llx\n",
              static_cast<unsigned long long>(fnv1a(knotmark::serialize(record))));

  auto cover = knotmark::read_cover(argv[1]);
  if (!cover) {
    std::printf("cover error: %s\n", cover.error().message.c_str());
    return 0;
  }
  std::printf("cover: %zu primitives, %zu slots, %zu unmarked nets, %zu face prints\n",
              cover->record.primitives.size(), cover->record.slots.size(), cover->record.unmarked_nets.size(),
              cover->record.faces ? cover->record.faces->size() : std::size_t(0));
  std::printf("cover record digest %016llx\n",
              static_cast<unsigned long long>(fnv1a(knotmark::serialize(cover->record))));
  return 0;
}
