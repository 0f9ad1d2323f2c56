// Writes a lofted solid whose sides are B-spline surfaces and whose edges are B-spline curves:
// a small "duct" through three wavy sections, as a CAD system would export it.
//   knotmark-sample-model OUT.step [--sides N] [--sections M] [--copies K]
// --copies K writes K such ducts side by side, each twisted a little more than the one before
// (distinct geometry, as the parts of a large model are): the way to a file of many megabytes
// with many faces, where more sections would only make a few surfaces larger.
#include <BRep_Builder.hxx>
#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeWire.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRepOffsetAPI_ThruSections.hxx>
#include <GeomAPI_Interpolate.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Writer.hxx>
#include <Standard_Failure.hxx>
#include <TColgp_HArray1OfPnt.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Wire.hxx>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

namespace {

constexpr double pi = 3.14159265358979323846;

// One section: `sides` B-spline edges around a wavy closed loop at height z about (cx, cy).
TopoDS_Wire make_section(int sides, double z, double radius, double twist, double cx, double cy) {
  BRepBuilderAPI_MakeWire wire;
  const int samples = 4;  // interpolation points per side, ends included
  gp_Pnt first_point, previous_end;
  for (int side = 0; side < sides; ++side) {
    Handle(TColgp_HArray1OfPnt) points = new TColgp_HArray1OfPnt(1, samples);
    for (int k = 0; k < samples; ++k) {
      const double t = (side + double(k) / (samples - 1)) / sides;
      const double angle = 2 * pi * t + twist;
      const double r = radius * (1.0 + 0.12 * std::sin(sides * 2 * pi * t) + 0.05 * std::cos(3 * angle));
      points->SetValue(k + 1, gp_Pnt(cx + r * std::cos(angle), cy + 0.8 * r * std::sin(angle), z));
    }
    // Neighbouring sides must share their end points exactly for the wire to close.
    if (side > 0) points->SetValue(1, previous_end);
    if (side == sides - 1) points->SetValue(samples, first_point);
    GeomAPI_Interpolate interpolate(points, Standard_False, 1e-9);
    interpolate.Perform();
    if (!interpolate.IsDone()) throw std::runtime_error("interpolation failed");
    wire.Add(BRepBuilderAPI_MakeEdge(interpolate.Curve()).Edge());
    if (side == 0) first_point = points->Value(1);
    previous_end = points->Value(samples);
  }
  return wire.Wire();
}

// The duct lofted through `sections` sections; copy c stands c places along a row of 100 mm
// pitch (ten to a row) and is twisted 0.05 rad more than copy c - 1. Null when the loft fails.
TopoDS_Shape make_duct(int sides, int sections, int c) {
  const double cx = 100.0 * (c % 10), cy = 100.0 * (c / 10), twist = 0.05 * c;
  BRepOffsetAPI_ThruSections loft(Standard_True /*solid*/, Standard_False /*smooth, not ruled*/);
  for (int s = 0; s < sections; ++s) {
    const double z = 40.0 * s;
    loft.AddWire(make_section(sides, z, 30.0 - 4.0 * s + 3.0 * (s % 2), 0.15 * s + twist, cx, cy));
  }
  loft.CheckCompatibility(Standard_False);
  loft.Build();
  if (!loft.IsDone() || !BRepCheck_Analyzer(loft.Shape()).IsValid()) return {};
  return loft.Shape();
}

int usage() {
  std::cerr << "usage: knotmark-sample-model OUT.step [--sides N] [--sections M] [--copies K]\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  std::string out = argv[1];
  int sides = 12, sections = 3, copies = 1;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--sides") sides = std::atoi(argv[i + 1]);
    else if (flag == "--sections") sections = std::atoi(argv[i + 1]);
    else if (flag == "--copies") copies = std::atoi(argv[i + 1]);
    else return usage();
  }
  if (sides < 3 || sections < 2 || copies < 1) return usage();
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));

  try {
    // One duct is written as the solid itself, more as a compound of solids.
    TopoDS_Shape model;
    TopoDS_Compound ducts;
    BRep_Builder builder;
    builder.MakeCompound(ducts);
    for (int c = 0; c < copies; ++c) {
      const TopoDS_Shape duct = make_duct(sides, sections, c);
      if (duct.IsNull()) {
        std::cerr << "knotmark-sample-model: the loft failed\n";
        return 2;
      }
      builder.Add(ducts, duct);
      if (c == 0) model = duct;
    }
    if (copies > 1) model = ducts;
    if (!STEPControl_Controller::Init()) return 2;
    Interface_Static::SetCVal("write.step.product.name", "knotmark sample duct");
    STEPControl_Writer writer;
    if (writer.Transfer(model, STEPControl_AsIs) != IFSelect_RetDone ||
        writer.Write(out.c_str()) != IFSelect_RetDone) {
      std::cerr << "knotmark-sample-model: cannot write " << out << '\n';
      return 2;
    }
  } catch (const Standard_Failure& e) {
    std::cerr << "knotmark-sample-model: OCCT: " << e.GetMessageString() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "knotmark-sample-model: " << e.what() << '\n';
    return 2;
  }
  std::cout << out << '\n';
  return 0;
}
