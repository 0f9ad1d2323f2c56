#include "step/occt_reader.h"

#include <HeaderSection_FileName.hxx>
#include <HeaderSection_FileSchema.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Reader.hxx>
#include <StepData_StepModel.hxx>
#include <StepGeom_Surface.hxx>
#include <StepGeom_SurfaceCurve.hxx>
#include <StepShape_EdgeCurve.hxx>
#include <StepShape_FaceSurface.hxx>
#include <TColStd_SequenceOfAsciiString.hxx>
#include <TopExp_Explorer.hxx>
#include <TransferBRep.hxx>
#include <Transfer_TransientProcess.hxx>
#include <XSControl_TransferReader.hxx>
#include <XSControl_WorkSession.hxx>

#include <boost/iostreams/device/array.hpp>
#include <boost/iostreams/stream.hpp>
#include <dlfcn.h>
#include <link.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

#include "brep/occt_guard.h"
#include "step/input_check.h"

namespace knotmark::step {
namespace {

std::string to_std(const Handle(TCollection_HAsciiString)& s) {
  return s.IsNull() ? std::string() : std::string(s->ToCString());
}

// OCCT names the file's length unit ("millimetre", "INCH", "METRE", ...); 0 when unknown.
double millimetres_per(std::string unit) {
  for (char& c : unit) c = char(std::tolower(static_cast<unsigned char>(c)));
  static const std::pair<const char*, double> known[] = {
      {"millimetre", 1.0}, {"mm", 1.0},         {"centimetre", 10.0}, {"metre", 1000.0},
      {"inch", 25.4},      {"foot", 304.8},     {"micrometre", 1e-3}, {"kilometre", 1e6},
      {"mile", 1609344.0}, {"decimetre", 100.0}};
  for (const auto& [name, factor] : known)
    if (unit == name) return factor;
  return 0.0;
}

FileInfo file_info(STEPControl_Reader& reader) {
  FileInfo info;
  Handle(StepData_StepModel) model = reader.StepModel();
  auto name = Handle(HeaderSection_FileName)::DownCast(
      model->HeaderEntity(STANDARD_TYPE(HeaderSection_FileName)));
  if (!name.IsNull()) {
    info.originating_system = to_std(name->OriginatingSystem());
    info.preprocessor = to_std(name->PreprocessorVersion());
  }
  auto schema = Handle(HeaderSection_FileSchema)::DownCast(
      model->HeaderEntity(STANDARD_TYPE(HeaderSection_FileSchema)));
  if (!schema.IsNull() && schema->NbSchemaIdentifiers() > 0)
    info.schema = to_std(schema->SchemaIdentifiersValue(1));
  TColStd_SequenceOfAsciiString lengths, angles, solid_angles;
  reader.FileUnits(lengths, angles, solid_angles);
  if (!lengths.IsEmpty()) info.length_unit = lengths.First().ToCString();
  info.length_factor_mm = millimetres_per(info.length_unit);
  return info;
}

// One pass over the transfer process: EntityFromShapeResult is O(N) per call and misses located faces.
void map_entities(STEPControl_Reader& reader, ReadModel& out) {
  Handle(StepData_StepModel) model = reader.StepModel();
  Handle(Transfer_TransientProcess) process = reader.WS()->TransferReader()->TransientProcess();
  for (Standard_Integer i = 1; i <= process->NbMapped(); ++i) {
    const Handle(Standard_Transient)& entity = process->Mapped(i);
    if (auto face = Handle(StepShape_FaceSurface)::DownCast(entity); !face.IsNull()) {
      TopoDS_Shape result = TransferBRep::ShapeResult(process, face);
      if (result.IsNull() || face->FaceGeometry().IsNull()) continue;
      const int id = model->IdentLabel(face->FaceGeometry());
      // Shape healing may have split the face: every piece keeps the entity's surface.
      for (TopExp_Explorer ex(result, TopAbs_FACE); ex.More(); ex.Next())
        out.face_surface_id.Bind(topology_key(ex.Current()), id);
    } else if (auto edge = Handle(StepShape_EdgeCurve)::DownCast(entity); !edge.IsNull()) {
      TopoDS_Shape result = TransferBRep::ShapeResult(process, edge);
      Handle(Standard_Transient) curve = edge->EdgeGeometry();
      if (auto surface_curve = Handle(StepGeom_SurfaceCurve)::DownCast(curve); !surface_curve.IsNull())
        curve = surface_curve->Curve3d();
      if (result.IsNull() || curve.IsNull()) continue;
      const int id = model->IdentLabel(curve);
      for (TopExp_Explorer ex(result, TopAbs_EDGE); ex.More(); ex.Next())
        out.edge_curve_id.Bind(topology_key(ex.Current()), id);
    }
  }
}

/// The XDE module (occt_reader.h, XdeReadCall): the file named by KNOTMARK_XDE_MODULE, else the
/// build tree's for programs of the build tree, else the installed one (installed_xde_module).
struct XdeModule {
  XdeReadFunction read = nullptr;
  XdeWriteFunction write = nullptr;
  std::string error;
};

bool in_build_tree() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  const std::string build = KNOTMARK_BUILD_DIR;
  return !ec && exe.compare(0, build.size(), build) == 0 && exe.size() > build.size() && exe[build.size()] == '/';
}

/// The directory of the file that holds this code: the program (knotmark statically linked) or
/// libknotmark.so. dladdr names the main program by argv[0], so /proc/self/exe names it here.
std::filesystem::path code_directory() {
  Dl_info info{};
  link_map* map = nullptr;
  static const char anchor = 0;
  std::error_code ec;
  if (::dladdr1(&anchor, &info, reinterpret_cast<void**>(&map), RTLD_DL_LINKMAP) && map && map->l_name &&
      *map->l_name)
    return std::filesystem::canonical(map->l_name, ec).parent_path();
  return std::filesystem::read_symlink("/proc/self/exe", ec).parent_path();
}

/// The installed module, found from where this code is so that an installed tree works from any
/// prefix: from a program in bin/ (KNOTMARK_XDE_MODULE_FROM_BINDIR), from the library in lib/,
/// and last the configure-time path, for a program installed elsewhere that links the static library.
std::string installed_xde_module() {
  const std::filesystem::path here = code_directory();
  std::error_code ec;
  for (const std::filesystem::path& candidate :
       {here / KNOTMARK_XDE_MODULE_FROM_BINDIR, here / "knotmark" / KNOTMARK_XDE_MODULE_NAME})
    if (!here.empty() && std::filesystem::is_regular_file(candidate, ec)) return candidate.lexically_normal().string();
  return KNOTMARK_XDE_MODULE_INSTALLED;
}

const XdeModule& xde_module() {
  static const XdeModule module = [] {
    XdeModule m;
    const char* chosen = std::getenv("KNOTMARK_XDE_MODULE");
    const std::string path = chosen && *chosen ? chosen : in_build_tree() ? KNOTMARK_XDE_MODULE_BUILD : installed_xde_module();
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = ::dlerror();
      m.error = "cannot load the XDE module " + path + (why ? std::string(": ") + why : std::string()) +
                "; KNOTMARK_XDE_MODULE gives its path";
      return m;
    }
    m.read = reinterpret_cast<XdeReadFunction>(::dlsym(handle, "knotmark_xde_read"));
    m.write = reinterpret_cast<XdeWriteFunction>(::dlsym(handle, "knotmark_xde_write"));
    if (!m.read || !m.write) m.error = path + " is no knotmark XDE module";
    return m;
  }();
  return module;
}

}  // namespace

Result<void> init_occt() {
  static bool done = false;
  if (done) return {};
  return occt::guarded("initialising OCCT", [&]() -> Result<void> {
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
    // STEPCAFControl_Controller::Init (XDE) runs in the XDE module, when it is first used.
    if (!STEPControl_Controller::Init())
      return fail(Errc::internal, "STEPControl_Controller::Init failed");
    done = true;
    return {};
  });
}

namespace {

/// What every reader does once the text is loaded: the file information and a root to transfer.
Result<void> read_header(STEPControl_Reader& reader, ReadModel& out, const std::string& name,
                         ReadDetail detail = ReadDetail::full) {
  if (detail == ReadDetail::full) out.info = file_info(reader);
  out.info.roots = reader.NbRootsForTransfer();
  if (out.info.roots == 0) return fail(Errc::no_shape, name + ": the file holds no transferable shape");
  return {};
}

/// What read_step does after the reader loaded the text: read_header, the transfer of every root
/// (with the reader's shape healing) and, for `full`, the entity maps. `name` names the text in
/// errors.
Result<ReadModel> transfer(STEPControl_Reader& reader, const std::string& name, ReadDetail detail = ReadDetail::full) {
  ReadModel out;
  if (auto ok = read_header(reader, out, name, detail); !ok) return Unexpected(ok.error());
  if (reader.TransferRoots() == 0 || reader.NbShapes() == 0)
    return fail(Errc::no_shape, name + ": the file holds no transferable shape");
  out.shape = reader.OneShape();
  if (out.shape.IsNull()) return fail(Errc::no_shape, name + ": the file holds no shape");
  if (detail == ReadDetail::full) map_entities(reader, out);
  return out;
}

Result<ReadModel> unreadable(const std::string& name) {
  return fail(Errc::parse_error, name + ": OCCT cannot read this file as STEP");
}

}  // namespace

Result<ReadModel> read_step(const std::filesystem::path& path, bool xde, ReadDetail detail) {
  // The checked text is dropped before OCCT reads the file again: OCCT's parse is the peak.
  if (auto checked = scan_input(path, InputUse::suspect); !checked) return Unexpected(checked.error());
  return read_checked_step(path, xde, detail);
}

Result<ReadModel> read_checked_step(const std::filesystem::path& path, bool xde, ReadDetail detail) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    return fail(Errc::io_error, path.string() + ": no such file");
  if (std::filesystem::is_directory(status))
    return fail(Errc::io_error, path.string() + ": is a directory, not a STEP file");
  if (std::filesystem::file_size(path, ec) == 0 || ec)
    return fail(Errc::parse_error, path.string() + ": empty file");
  if (auto ok = init_occt(); !ok) return Unexpected(ok.error());

  return occt::guarded("reading STEP", [&]() -> Result<ReadModel> {
    const std::string name = path.string();
    if (!xde) {
      STEPControl_Reader reader;
      if (reader.ReadFile(name.c_str()) != IFSelect_RetDone) return unreadable(name);
      return transfer(reader, name, detail);
    }
    ReadModel out;
    Result<void> header;
    // What the plain reader's transfer() does, split around the XDE transfer.
    auto after_read = [&](STEPControl_Reader& reader) {
      header = read_header(reader, out, name);
      return bool(header);
    };
    const XdeModule& module = xde_module();
    if (!module.read) return fail(Errc::internal, module.error);
    XdeReadCall call;
    call.path = name.c_str();
    call.after_read = after_read;
    call.after_transfer = [&](STEPControl_Reader& reader) { map_entities(reader, out); };
    module.read(call);
    switch (call.status) {
      case XdeReadCall::Status::unreadable: return unreadable(name);
      case XdeReadCall::Status::stopped: return Unexpected(header.error());
      case XdeReadCall::Status::no_shape: return fail(Errc::no_shape, name + ": the file holds no shape");
      case XdeReadCall::Status::ok: break;
    }
    out.shape = call.shape;
    out.document = call.document;
    return out;
  });
}

Result<ReadModel> read_step_text(std::string_view text, const std::string& name) {
  if (text.empty()) return fail(Errc::parse_error, name + ": empty file");
  if (auto ok = init_occt(); !ok) return Unexpected(ok.error());
  return occt::guarded("reading STEP", [&]() -> Result<ReadModel> {
    // XSControl_Reader::ReadStream and ReadFile differ only in where StepFile_Read takes its
    // std::istream from (OCCT 7.6 StepSelect_WorkLibrary, StepFile_Read.cxx: ReadFile opens an
    // std::ifstream on the path, in binary mode); the parser, the model, InitTransferReader and
    // the transfer below are the same. The stream reads the caller's bytes in place (Boost's
    // array device; std::ispanstream is C++23).
    boost::iostreams::stream<boost::iostreams::array_source> in(text.data(), text.size());
    STEPControl_Reader reader;
    if (reader.ReadStream(name.c_str(), in) != IFSelect_RetDone) return unreadable(name);
    return transfer(reader, name);
  });
}

Result<std::string> write_document(const ReadModel& model, const std::filesystem::path& scratch) {
  return occt::guarded("writing STEP through XDE", [&]() -> Result<std::string> {
    if (model.document.IsNull()) return fail(Errc::internal, "no XDE document to write");
    const XdeModule& module = xde_module();
    if (!module.write) return fail(Errc::internal, module.error);
    const std::string name = scratch.string();
    XdeWriteCall call;
    call.document = model.document;
    call.path = name.c_str();
    module.write(call);
    if (!call.error.empty()) return fail(Errc::internal, call.error);
    auto bytes = [&]() -> Result<std::string> {
      std::ifstream in(scratch, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      if (!in) return fail(Errc::io_error, "cannot read back " + scratch.string());
      return text.str();
    }();
    std::error_code ec;
    std::filesystem::remove(scratch, ec);
    return bytes;
  });
}

}  // namespace knotmark::step
