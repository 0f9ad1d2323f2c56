// Edge tolerances as plain OCCT reads a STEP file (docs/pipeline.md, "Known limits"): run it on a
// cover and on its marked copy to see what the reader's own healing makes of each. OCCT rebuilds
// missing pcurves by approximation and raises tolerances where that falls short; the mark changes
// the surfaces' parameterization, hence that approximation.
//
// Usage: knotmark-reread-tolerances FILE...   One line per file; exit 2 if one cannot be read.

#include <algorithm>
#include <cstdio>
#include <vector>

#include <BRep_Tool.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Reader.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>

/// Edges above this tolerance are counted (100 × Precision::Confusion(), OCCT's default).
constexpr double raised_tolerance = 1e-5;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE...\n", argv[0]);
    return 1;
  }
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  STEPControl_Controller::Init();
  int status = 0;
  for (int i = 1; i < argc; ++i) {
    STEPControl_Reader reader;
    if (reader.ReadFile(argv[i]) != IFSelect_RetDone) {
      std::fprintf(stderr, "%s: not read\n", argv[i]);
      status = 2;
      continue;
    }
    reader.TransferRoots();
    std::vector<double> tolerances;
    for (TopExp_Explorer e(reader.OneShape(), TopAbs_EDGE); e.More(); e.Next())
      tolerances.push_back(BRep_Tool::Tolerance(TopoDS::Edge(e.Current())));
    const auto raised = std::count_if(tolerances.begin(), tolerances.end(), [](double t) { return t > raised_tolerance; });
    const double worst = tolerances.empty() ? 0.0 : *std::max_element(tolerances.begin(), tolerances.end());
    std::printf("%s: %zu edges, %td above %g, max tolerance %.6g\n", argv[i], tolerances.size(), raised, raised_tolerance,
                worst);
  }
  return status;
}
