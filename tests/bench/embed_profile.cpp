// Phase timings of an embed, for docs/PERFORMANCE.md: the steps of knotmark::embed_file redone one
// by one through the public API (read + transfer, survey, deep copy, embed, check_mark), what a
// whole-model check would cost instead (BRepCheck and adaptive area/volume of both shapes),
// and finally embed_file itself, whose time minus the steps above is the text side (scan, splice,
// self-checks, write). A profile without a profiler: the parts are OCCT calls, timed directly.
//
// Usage: knotmark-embed-profile FILE   (prints one "phase seconds" line per phase)

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <BRepBndLib.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <Bnd_Box.hxx>
#include <BRepGProp.hxx>
#include <GProp_GProps.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Reader.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS_Shape.hxx>

#include "knotmark/brep.h"
#include "knotmark/codec.h"
#include "knotmark/key.h"
#include "knotmark/knotmark.h"

namespace {

using Clock = std::chrono::steady_clock;

class Timer {
 public:
  double lap() {
    const auto now = Clock::now();
    const double s = std::chrono::duration<double>(now - start_).count();
    start_ = now;
    return s;
  }

 private:
  Clock::time_point start_ = Clock::now();
};

void report(const char* phase, double seconds) { std::printf("%-34s %9.3f\n", phase, seconds); }

// check_mark's integration, as lib/src/brep/check.cpp calls it (same requested precisions).
void properties(const TopoDS_Shape& s, double eps) {
  GProp_GProps a;
  BRepGProp::SurfaceProperties(s, a, eps);
  TopTools_IndexedMapOfShape solids;
  TopExp::MapShapes(s, TopAbs_SOLID, solids);
  if (solids.Extent() > 0) {
    GProp_GProps v;
    BRepGProp::VolumeProperties(s, v, eps);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s FILE\n", argv[0]);
    return 1;
  }
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  STEPControl_Controller::Init();
  Timer t;
  STEPControl_Reader reader;
  if (reader.ReadFile(argv[1]) != IFSelect_RetDone) return 2;
  report("ReadFile", t.lap());
  reader.TransferRoots();
  TopoDS_Shape shape = reader.OneShape();
  report("TransferRoots", t.lap());

  // The model size (bounding-box diagonal): brep::model_size uses the optimal box (a PSO search
  // per face); the plain box, for comparison.
  {
    Bnd_Box optimal;
    BRepBndLib::AddOptimal(shape, optimal, Standard_False, Standard_False);
    report("  model_size: AddOptimal box", t.lap());
    Bnd_Box plain;
    BRepBndLib::Add(shape, plain, Standard_False);
    report("  model_size: plain Add box", t.lap());
    std::printf("%-34s %9.3g\n", "  diagonal optimal / plain", std::sqrt(optimal.SquareExtent() / plain.SquareExtent()));
  }

  const knotmark::OffsetCode code;
  auto survey = knotmark::survey(shape, code);
  if (!survey) return 2;
  report("survey (discover slots)", t.lap());
  std::printf("%-34s %9zu\n", "slots", survey->slots());
  auto cover = knotmark::deep_copy(shape);
  if (!cover) return 2;
  report("deep copy (cover)", t.lap());

  // Symbols do not change the cost: any valid ones will do.
  std::vector<std::uint32_t> symbols(survey->slots());
  for (std::size_t i = 0; i < symbols.size(); ++i) symbols[i] = std::uint32_t((i * 37) % 256);
  if (auto e = knotmark::embed(shape, symbols, code); !e) {
    std::fprintf(stderr, "embed: %s\n", e.error().message.c_str());
    return 2;
  }
  report("embed (maps, new geometry)", t.lap());

  auto check = knotmark::check_mark(*cover, shape);
  if (!check) return 2;
  const double check_total = t.lap();
  report("check_mark total", check_total);
  std::printf("%-34s %9zu of %zu\n", "  faces compared (changed)", check->faces_compared, check->faces_after);
  std::printf("%-34s %9.0e\n", "  finest integration eps", check->finest_eps);

  // For comparison, what check_mark did before it compared changed faces only: BRepCheck and
  // adaptive area + volume of both whole shapes.
  auto part = [&](const char* name, auto&& f) {
    t.lap();
    f();
    report(name, t.lap());
  };
  part("  (whole-model BRepCheck, both)", [&] {
    BRepCheck_Analyzer a(*cover);
    BRepCheck_Analyzer b(shape);
    (void)a.IsValid();
    (void)b.IsValid();
  });
  part("  (whole-model area+volume 1e-10)", [&] { properties(*cover, 1e-10); properties(shape, 1e-10); });

  // The whole pipeline once, for the text side (its own read, survey, copy, embed, check included).
  std::array<std::uint8_t, knotmark::SecretKey::size> key_bytes{};
  key_bytes[0] = 1;
  const knotmark::SecretKey key(key_bytes);
  const std::string payload = "bench message 16";
  knotmark::MarkOptions options;
  options.accept_low_redundancy = true;
  const auto out = std::filesystem::temp_directory_path() / "knotmark-embed-profile.step";
  t.lap();
  auto summary = knotmark::embed_file(argv[1], out,
                                      {reinterpret_cast<const std::uint8_t*>(payload.data()), payload.size()},
                                      key, options);
  report("embed_file total", t.lap());
  std::printf("%-34s %9s\n", "  (embed_file result)", summary ? "ok" : summary.error().message.substr(0, 60).c_str());
  std::filesystem::remove(out);
  return 0;
}
