#pragma once
// Reads a STEP file with OCCT into a shape, and keeps the link from every face and edge to the
// STEP entity that holds its geometry (one pass over the reader's transfer map), so that the
// splice writer can rewrite exactly those instances.

#include <NCollection_DataMap.hxx>
#include <Standard_Transient.hxx>
#include <TopTools_ShapeMapHasher.hxx>
#include <TopoDS_Shape.hxx>

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "knotmark/result.h"

class STEPControl_Reader;

namespace knotmark::step {

/// What the file says about itself, for `inspect` and the registry.
struct FileInfo {
  std::string schema;              ///< first FILE_SCHEMA identifier, e.g. AUTOMOTIVE_DESIGN
  std::string originating_system;  ///< FILE_NAME originating_system
  std::string preprocessor;        ///< FILE_NAME preprocessor_version
  std::string length_unit;         ///< as OCCT names it: "mm", "inch", "m", ...
  double length_factor_mm = 0.0;   ///< file length unit in mm (OCCT scales poles by it); 0 unknown
  int roots = 0;                   ///< transferable roots
};

/// A read model. Keys of the maps are shapes without location and orientation (TShape identity).
struct ReadModel {
  TopoDS_Shape shape;
  FileInfo info;
  /// face → #id of its surface entity (FACE_SURFACE.face_geometry)
  NCollection_DataMap<TopoDS_Shape, int, TopTools_ShapeMapHasher> face_surface_id;
  /// edge → #id of its 3D curve entity (EDGE_CURVE.edge_geometry, through SURFACE_CURVE.curve_3d)
  NCollection_DataMap<TopoDS_Shape, int, TopTools_ShapeMapHasher> edge_curve_id;
  /// The XDE document (a TDocStd_Document: assembly structure, names, colours, layers) when read
  /// with `xde`; its shapes share their geometry with `shape`, so marking `shape` marks the
  /// document. Held as a transient so that this header needs no XDE toolkit (see XdeModule).
  Handle(Standard_Transient) document;
};

/// Calls STEPControl_Controller::Init once and silences OCCT's console messages
/// (settings made before Init are silently ignored).
/// Not thread-safe, like OCCT 7.6's translator itself (its unit factors and parser are
/// process-wide): call from one thread.
Result<void> init_occt();

/// What a read fills besides the shape and `info.roots`: `full` also the rest of `info` and the
/// entity maps; `shape` leaves them empty, for a caller that needs only the shape's geometry
/// (extraction: OCCT's unit lookup walks the whole model, and the maps are one more pass).
enum class ReadDetail { full, shape };

/// Checks the file's text as a suspect (scan_input, InputUse::suspect: what would crash OCCT is
/// refused), then reads it with OCCT (read_checked_step). Errors: io_error (missing, unreadable,
/// a directory, not a regular file), parse_error (the check or OCCT refuses the file), no_shape
/// (nothing transferable), internal. `detail` applies to the plain read (the XDE read is always full).
Result<ReadModel> read_step(const std::filesystem::path& path, bool xde = false, ReadDetail detail = ReadDetail::full);

/// OCCT's read of a file whose text the caller has already passed through scan_input (load does,
/// as a cover). \pre check_input accepted the file's bytes. Errors as read_step.
Result<ReadModel> read_checked_step(const std::filesystem::path& path, bool xde = false, ReadDetail detail = ReadDetail::full);

/// OCCT's plain read (no XDE) of STEP text held in memory: the same parser, transfer and shape
/// healing as read_step of a file holding these bytes (XSControl_Reader::ReadStream), without a
/// scratch file. `name` names the text in error messages. \pre `text` passed check_input (embed
/// reads back its splice of a checked cover). Errors as read_step.
Result<ReadModel> read_step_text(std::string_view text, const std::string& name);

/// Writes `model.document` through XDE with 17-digit reals (so that every real reads
/// back bit-exactly; OCCT's default writes 12) and returns the bytes.
/// Errors: internal.
Result<std::string> write_document(const ReadModel& model, const std::filesystem::path& scratch);

/// The XDE half of the reader lives in a module of its own (libknotmark_xde.so, xde_module.cpp),
/// loaded with dlopen only when a document is read or written: XDE's toolkits pull in OCCT's
/// visualisation (TKV3d, TKService and their image, font and X11 libraries), 48 shared libraries
/// that cost every other command ~13 MB of resident memory and tens of milliseconds at start-up.
/// These are the calls between the two halves (same compiler and OCCT on both sides).
struct XdeReadCall {
  const char* path = nullptr;
  /// Called with the XDE reader's STEP reader after ReadFile succeeded; false stops the read.
  std::function<bool(STEPControl_Reader&)> after_read;
  /// Called after the transfer, with the free shapes' shape set.
  std::function<void(STEPControl_Reader&)> after_transfer;
  TopoDS_Shape shape;
  Handle(Standard_Transient) document;
  enum class Status { ok, unreadable, stopped, no_shape } status = Status::ok;
};
struct XdeWriteCall {
  Handle(Standard_Transient) document;
  const char* path = nullptr;
  std::string error;  ///< empty on success
};
/// The module's entry points (extern "C" names knotmark_xde_read / knotmark_xde_write).
using XdeReadFunction = void (*)(XdeReadCall&);
using XdeWriteFunction = void (*)(XdeWriteCall&);

/// The key under which ReadModel's maps store a face or edge.
inline TopoDS_Shape topology_key(const TopoDS_Shape& s) {
  return s.Located(TopLoc_Location()).Oriented(TopAbs_FORWARD);
}

}  // namespace knotmark::step
