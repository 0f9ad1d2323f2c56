// The XDE half of the STEP reader and writer, built as the module libknotmark_xde.so and loaded
// by occt_reader.cpp only when a document is needed (see XdeModule in occt_reader.h: linking XDE
// into every program costs start-up time and memory that no other command needs). OCCT
// exceptions pass through to the caller, which is guarded.
#include <BRep_Builder.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IFSelect_ShareOut.hxx>
#include <STEPCAFControl_Controller.hxx>
#include <STEPCAFControl_Reader.hxx>
#include <STEPCAFControl_Writer.hxx>
#include <StepSelect_FloatFormat.hxx>
#include <TDF_LabelSequence.hxx>
#include <TDocStd_Document.hxx>
#include <TopoDS_Compound.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <XSControl_WorkSession.hxx>

#include "step/occt_reader.h"

namespace {

void init_xde() {
  // After STEPControl_Controller::Init (init_occt, which the caller ran): the XDE statics.
  static const bool done = STEPCAFControl_Controller::Init();
  (void)done;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) void knotmark_xde_read(knotmark::step::XdeReadCall& call) {
  using Status = knotmark::step::XdeReadCall::Status;
  init_xde();
  STEPCAFControl_Reader caf;
  STEPControl_Reader& reader = caf.ChangeReader();
  if (reader.ReadFile(call.path) != IFSelect_RetDone) {
    call.status = Status::unreadable;
    return;
  }
  if (!call.after_read(reader)) {
    call.status = Status::stopped;
    return;
  }
  Handle(TDocStd_Document) document;
  XCAFApp_Application::GetApplication()->NewDocument("MDTV-XCAF", document);
  if (!caf.Transfer(document)) {
    call.status = Status::no_shape;
    return;
  }
  TDF_LabelSequence labels;
  XCAFDoc_DocumentTool::ShapeTool(document->Main())->GetFreeShapes(labels);
  TopoDS_Compound all;
  BRep_Builder builder;
  builder.MakeCompound(all);
  for (const TDF_Label& label : labels) builder.Add(all, XCAFDoc_ShapeTool::GetShape(label));
  call.shape = labels.Length() == 1 ? XCAFDoc_ShapeTool::GetShape(labels.First()) : TopoDS_Shape(all);
  call.document = document;
  if (call.shape.IsNull()) {
    call.status = Status::no_shape;
    return;
  }
  call.after_transfer(reader);
  call.status = Status::ok;
}

extern "C" __attribute__((visibility("default"))) void knotmark_xde_write(knotmark::step::XdeWriteCall& call) {
  init_xde();
  const Handle(TDocStd_Document) document = Handle(TDocStd_Document)::DownCast(call.document);
  if (document.IsNull()) {
    call.error = "no XDE document to write";
    return;
  }
  STEPCAFControl_Writer writer;
  if (!writer.Transfer(document, STEPControl_AsIs)) {
    call.error = "XDE transfer of the marked document failed";
    return;
  }
  // 17 significant digits with a decimal point, no zero suppression, no range format: the
  // only float format that reads back exactly (SetDefault above 12 digits truncates exponents).
  Handle(StepSelect_FloatFormat) format = new StepSelect_FloatFormat();
  format->SetFormat("%#.17G");
  format->SetZeroSuppress(Standard_False);
  format->SetFormatForRange("", 0., 0.);
  Handle(XSControl_WorkSession) session = writer.ChangeWriter().WS();
  session->AddItem(format);
  if (!session->SetAppliedModifier(format, session->ShareOut())) {
    call.error = "cannot apply the 17-digit float format";
    return;
  }
  if (writer.Write(call.path) != IFSelect_RetDone) call.error = std::string("writing ") + call.path + " failed";
}
