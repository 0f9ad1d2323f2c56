#include "step_io.h"

#include <IFSelect_ReturnStatus.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Reader.hxx>
#include <STEPControl_Writer.hxx>
#include <StepSelect_FloatFormat.hxx>
#include <IFSelect_ShareOut.hxx>
#include <XSControl_WorkSession.hxx>

namespace knotmark::test_support {

void silence_occt() {
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
}

bool write_step_exact(const TopoDS_Shape& shape, const std::string& path) {
  if (!STEPControl_Controller::Init()) return false;  // statics set before Init are ignored
  // Keep instances as instances: with the default (write.step.assembly = 0) the writer bakes each
  // instance's location into copies of its geometry, so a part's nets leave the part's frame.
  if (!Interface_Static::SetIVal("write.step.assembly", 1)) return false;
  STEPControl_Writer writer;
  if (writer.Transfer(shape, STEPControl_AsIs) != IFSelect_RetDone) return false;
  Handle(StepSelect_FloatFormat) format = new StepSelect_FloatFormat();
  format->SetFormat("%#.17G");
  format->SetZeroSuppress(Standard_False);  // mandatory with long formats (exponent truncation bug)
  format->SetFormatForRange("", 0., 0.);
  Handle(XSControl_WorkSession) ws = writer.WS();
  ws->AddItem(format);
  if (!ws->SetAppliedModifier(format, ws->ShareOut())) return false;
  return writer.Write(path.c_str()) == IFSelect_RetDone;
}

TopoDS_Shape read_step(const std::string& path) {
  STEPControl_Reader reader;
  if (reader.ReadFile(path.c_str()) != IFSelect_RetDone) return {};
  reader.TransferRoots();
  return reader.NbShapes() > 0 ? reader.OneShape() : TopoDS_Shape();
}

}  // namespace knotmark::test_support
