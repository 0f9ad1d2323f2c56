#include "attacks.h"

#include <BRepBuilderAPI_Transform.hxx>
#include <BRepTools_Modification.hxx>
#include <BRepTools_Modifier.hxx>
#include <BRepTools_ReShape.hxx>
#include <BRep_Tool.hxx>
#include <Geom2d_Curve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_RectangularTrimmedSurface.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IFSelect_ShareOut.hxx>
#include <IGESControl_Controller.hxx>
#include <IGESControl_Reader.hxx>
#include <IGESControl_Writer.hxx>
#include <Interface_Static.hxx>
#include <STEPCAFControl_Controller.hxx>
#include <STEPCAFControl_Reader.hxx>
#include <STEPCAFControl_Writer.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Reader.hxx>
#include <STEPControl_Writer.hxx>
#include <Standard_Failure.hxx>
#include <StepSelect_FloatFormat.hxx>
#include <TDF_Label.hxx>
#include <TDocStd_Document.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <XSControl_WorkSession.hxx>
#include <gp_Ax1.hxx>
#include <gp_Ax2d.hxx>
#include <gp_Trsf.hxx>
#include <gp_Trsf2d.hxx>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "step/bspline_entity.h"
#include "step/part21.h"

namespace knotmark::robust {
namespace {

Result<void> write_bytes(const fs::path& out, const std::string& bytes) {
  std::ofstream os(out, std::ios::binary | std::ios::trunc);
  os.write(bytes.data(), std::streamsize(bytes.size()));
  if (!os) return fail(Errc::io_error, "cannot write " + out.string());
  return {};
}

// ---------------------------------------------------------------------------------------------
// Tokens of instance text. The scanner gives instance byte ranges; inside them we only need to
// find `#N` and REAL tokens outside strings and comments, which is simpler than building trees.

enum class Token { ref, real, other };

/// Calls `rewrite(kind, token)` for every ref and number token of `text` and returns the text
/// with each token replaced by what `rewrite` returned.
std::string rewrite_tokens(std::string_view text, const std::function<std::string(Token, std::string_view)>& rewrite) {
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  std::size_t i = 0;
  const auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\'' || c == '"') {  // string or binary: copy through the closing quote ('' escapes)
      std::size_t j = i + 1;
      while (j < text.size()) {
        if (text[j] == c) {
          if (c == '\'' && j + 1 < text.size() && text[j + 1] == '\'') { j += 2; continue; }
          break;
        }
        ++j;
      }
      out.append(text.substr(i, j + 1 - i));
      i = j + 1;
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      const std::size_t j = text.find("*/", i + 2);
      const std::size_t end = j == std::string_view::npos ? text.size() : j + 2;
      out.append(text.substr(i, end - i));
      i = end;
    } else if (c == '#' && i + 1 < text.size() && is_digit(text[i + 1])) {
      std::size_t j = i + 1;
      while (j < text.size() && is_digit(text[j])) ++j;
      out += rewrite(Token::ref, text.substr(i, j - i));
      i = j;
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t j = i;
      while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) || text[j] == '_' || text[j] == '-')) ++j;
      out.append(text.substr(i, j - i));
      i = j;
    } else if (c == '.' && i + 1 < text.size() && std::isalpha(static_cast<unsigned char>(text[i + 1]))) {
      const std::size_t j = text.find('.', i + 1);  // enumeration .NAME.
      const std::size_t end = j == std::string_view::npos ? text.size() : j + 1;
      out.append(text.substr(i, end - i));
      i = end;
    } else if (is_digit(c) || ((c == '-' || c == '+') && i + 1 < text.size() && is_digit(text[i + 1]))) {
      std::size_t j = i + 1;
      bool real = false;
      while (j < text.size()) {
        const char d = text[j];
        if (is_digit(d)) { ++j; continue; }
        if (d == '.') { real = true; ++j; continue; }
        if ((d == 'E' || d == 'e') && j + 1 < text.size()) {
          real = true;
          ++j;
          if (text[j] == '+' || text[j] == '-') ++j;
          continue;
        }
        break;
      }
      out += rewrite(real ? Token::real : Token::other, text.substr(i, j - i));
      i = j;
    } else {
      out += c;
      ++i;
    }
  }
  return out;
}

/// The file with every instance's text passed through `transform` (gaps copied as they are).
std::string transform_instances(const step::Part21File& file,
                                const std::function<std::string(const step::InstanceRecord&)>& transform) {
  const std::string& bytes = file.bytes();
  std::string out;
  out.reserve(bytes.size() + bytes.size() / 4);
  std::size_t at = 0;
  for (const step::InstanceRecord& instance : file.instances()) {
    out.append(bytes, at, instance.text.begin - at);
    out += transform(instance);
    at = instance.text.end;
  }
  out.append(bytes, at, std::string::npos);
  return out;
}

// ---------------------------------------------------------------------------------------------
// OCCT reading and writing.

struct OcctInit {
  OcctInit() {
    STEPControl_Controller::Init();
    STEPCAFControl_Controller::Init();
    IGESControl_Controller::Init();
  }
};
void init_occt() { static OcctInit once; }

template <class F>
Result<void> guarded(const char* what, F&& f) {
  try {
    return f();
  } catch (const Standard_Failure& e) {
    return fail(Errc::internal, std::string(what) + ": OCCT " + e.DynamicType()->Name() + ": " +
                                    (e.GetMessageString() ? e.GetMessageString() : ""));
  }
}

Result<TopoDS_Shape> read_shape(const fs::path& path) {
  init_occt();
  TopoDS_Shape shape;
  auto r = guarded("read", [&]() -> Result<void> {
    STEPControl_Reader reader;
    if (reader.ReadFile(path.c_str()) != IFSelect_RetDone) return fail(Errc::parse_error, "OCCT cannot read " + path.string());
    reader.TransferRoots();
    if (reader.NbShapes() == 0) return fail(Errc::no_shape, "no shape in " + path.string());
    shape = reader.OneShape();
    return {};
  });
  if (!r) return Unexpected(r.error());
  return shape;
}

/// "%#.17G", zero suppression off, no range format (occt-7.6-facts §3.1 (a)).
bool apply_exact_format(const Handle(XSControl_WorkSession)& ws) {
  Handle(StepSelect_FloatFormat) format = new StepSelect_FloatFormat();
  format->SetFormat("%#.17G");
  format->SetZeroSuppress(Standard_False);
  format->SetFormatForRange("", 0., 0.);
  ws->AddItem(format);
  return ws->SetAppliedModifier(format, ws->ShareOut());
}

/// STEPControl_Writer with its defaults (write.step.assembly as set, 12-digit reals unless exact).
Result<void> write_shape(const TopoDS_Shape& shape, const fs::path& out, bool exact) {
  init_occt();
  return guarded("write", [&]() -> Result<void> {
    STEPControl_Writer writer;
    if (writer.Transfer(shape, STEPControl_AsIs) != IFSelect_RetDone) return fail(Errc::internal, "STEP transfer failed");
    if (exact && !apply_exact_format(writer.WS())) return fail(Errc::internal, "float format not applied");
    if (writer.Write(out.c_str()) != IFSelect_RetDone) return fail(Errc::io_error, "cannot write " + out.string());
    return {};
  });
}

Result<void> shape_attack(const AttackInput& in, const fs::path& out,
                          const std::function<Result<TopoDS_Shape>(const TopoDS_Shape&)>& change) {
  auto shape = read_shape(in.marked);
  if (!shape) return Unexpected(shape.error());
  TopoDS_Shape changed;
  auto r = guarded("attack", [&]() -> Result<void> {
    auto c = change(*shape);
    if (!c) return Unexpected(c.error());
    changed = *c;
    return {};
  });
  if (!r) return r;
  return write_shape(changed, out, true);
}

Handle(TDocStd_Document) new_document() {
  Handle(TDocStd_Document) doc;
  XCAFApp_Application::GetApplication()->NewDocument("MDTV-XCAF", doc);
  return doc;
}

Result<void> write_document(const Handle(TDocStd_Document)& doc, const fs::path& out, bool exact) {
  STEPCAFControl_Writer writer;
  if (!writer.Transfer(doc, STEPControl_AsIs)) return fail(Errc::internal, "XDE transfer failed");
  if (exact && !apply_exact_format(writer.ChangeWriter().WS())) return fail(Errc::internal, "float format not applied");
  if (writer.Write(out.c_str()) != IFSelect_RetDone) return fail(Errc::io_error, "cannot write " + out.string());
  return {};
}

// ---------------------------------------------------------------------------------------------
// The attacks.

Result<void> reexport(const AttackInput& in, const fs::path& out, bool exact) {
  auto shape = read_shape(in.marked);
  if (!shape) return Unexpected(shape.error());
  return write_shape(*shape, out, exact);
}
Result<void> reexport12(const AttackInput& in, const fs::path& out) { return reexport(in, out, false); }
Result<void> reexport17(const AttackInput& in, const fs::path& out) { return reexport(in, out, true); }

Result<void> reexport_xde(const AttackInput& in, const fs::path& out) {
  init_occt();
  return guarded("xde", [&]() -> Result<void> {
    Handle(TDocStd_Document) doc = new_document();
    STEPCAFControl_Reader reader;
    if (reader.ReadFile(in.marked.c_str()) != IFSelect_RetDone) return fail(Errc::parse_error, "XDE cannot read");
    if (!reader.Transfer(doc)) return fail(Errc::internal, "XDE transfer failed");
    auto r = write_document(doc, out, false);
    doc->Close();
    return r;
  });
}

Result<void> iges_roundtrip(const AttackInput& in, const fs::path& out) {
  auto shape = read_shape(in.marked);
  if (!shape) return Unexpected(shape.error());
  const fs::path iges = fs::path(out).replace_extension(".igs");
  TopoDS_Shape back;
  auto r = guarded("iges", [&]() -> Result<void> {
    IGESControl_Writer writer("MM", 0);  // default mode: trimmed surfaces (faces), as a user gets it
    if (!writer.AddShape(*shape)) return fail(Errc::internal, "IGES AddShape failed");
    writer.ComputeModel();
    if (!writer.Write(iges.c_str())) return fail(Errc::io_error, "cannot write " + iges.string());
    IGESControl_Reader reader;
    if (reader.ReadFile(iges.c_str()) != IFSelect_RetDone) return fail(Errc::parse_error, "IGES read failed");
    reader.TransferRoots();
    if (reader.NbShapes() == 0) return fail(Errc::no_shape, "no shape from IGES");
    back = reader.OneShape();
    return {};
  });
  std::error_code ec;
  fs::remove(iges, ec);
  if (!r) return r;
  return write_shape(back, out, true);
}

Result<void> renumber(const AttackInput& in, const fs::path& out) {
  auto bytes = step::read_bytes(in.marked);
  if (!bytes) return Unexpected(bytes.error());
  auto text = renumber_text(*bytes, in.seed);
  if (!text) return Unexpected(text.error());
  return write_bytes(out, *text);
}

Result<void> reverse_order(const AttackInput& in, const fs::path& out) {
  auto bytes = step::read_bytes(in.marked);
  if (!bytes) return Unexpected(bytes.error());
  auto text = reverse_text(*bytes);
  if (!text) return Unexpected(text.error());
  return write_bytes(out, *text);
}

Result<void> round_reals(const AttackInput& in, const fs::path& out, int digits) {
  auto bytes = step::read_bytes(in.marked);
  if (!bytes) return Unexpected(bytes.error());
  auto text = round_reals_text(*bytes, digits);
  if (!text) return Unexpected(text.error());
  return write_bytes(out, *text);
}
Result<void> round10(const AttackInput& in, const fs::path& out) { return round_reals(in, out, 10); }
Result<void> round8(const AttackInput& in, const fs::path& out) { return round_reals(in, out, 8); }
Result<void> round6(const AttackInput& in, const fs::path& out) { return round_reals(in, out, 6); }

/// mm -> inch: scale 1/25.4 about the origin, a rotation about a skew axis and a translation.
gp_Trsf mm_to_inch_motion() {
  gp_Trsf rotation, translation, scale;
  rotation.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(1, 2, 3)), 0.7);
  translation.SetTranslation(gp_Vec(12.5, -40.0, 7.25));
  scale.SetScale(gp_Pnt(0, 0, 0), 1.0 / 25.4);
  return scale * translation * rotation;
}

Result<void> similarity(const AttackInput& in, const fs::path& out) {
  return shape_attack(in, out, [](const TopoDS_Shape& shape) -> Result<TopoDS_Shape> {
    BRepBuilderAPI_Transform transform(shape, mm_to_inch_motion(), true);
    if (!transform.IsDone()) return fail(Errc::internal, "BRepBuilderAPI_Transform failed");
    return transform.Shape();
  });
}

Result<void> new_assembly(const AttackInput& in, const fs::path& out) {
  auto shape = read_shape(in.marked);
  if (!shape) return Unexpected(shape.error());
  return guarded("assembly", [&]() -> Result<void> {
    Handle(TDocStd_Document) doc = new_document();
    Handle(XCAFDoc_ShapeTool) tool = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
    const TDF_Label part = tool->AddShape(*shape, true);  // XDE default: a compound stays an assembly
    const TDF_Label assembly = tool->NewShape();
    gp_Trsf place;
    place.SetRotation(gp_Ax1(gp_Pnt(10, 0, 0), gp_Dir(0, 0, 1)), 1.2);
    place.SetTranslationPart(gp_Vec(100, 50, -20));
    tool->AddComponent(assembly, part, TopLoc_Location(place));
    tool->UpdateAssemblies();
    auto r = write_document(doc, out, true);
    doc->Close();
    return r;
  });
}

/// Every knot vector of every B-spline entity with explicit knots mapped affinely onto [0, 1];
/// nothing else changes (the pcurves no longer match their surfaces; OCCT's healing re-projects).
Result<void> renormalize(const AttackInput& in, const fs::path& out) {
  auto file = step::scan_file(in.marked);
  if (!file) return Unexpected(file.error());
  std::string error;
  const auto unit = [](const std::vector<double>& knots) {
    std::vector<double> unit_knots(knots);
    const double a = knots.front(), b = knots.back();
    for (double& k : unit_knots) k = (k - a) / (b - a);
    unit_knots.front() = 0.0;
    unit_knots.back() = 1.0;
    return unit_knots;
  };
  std::string text = transform_instances(*file, [&](const step::InstanceRecord& instance) {
    const std::string original(file->text(instance));
    if (!step::is_bspline_with_knots(*file, instance)) return original;
    auto view = step::view_bspline(*file, instance);
    if (!view) return original;  // implicit knots or malformed: left alone
    step::BsplineEdit edit;
    edit.u_knots = unit(view->u.knots);
    if (view->kind == step::BsplineKind::surface) edit.v_knots = unit(view->v.knots);
    auto formatted = step::format_bspline(*file, *view, edit);
    if (!formatted) {
      error = formatted.error().message;
      return original;
    }
    return *formatted;
  });
  if (!error.empty()) return fail(Errc::internal, error);
  return write_bytes(out, text);
}

// Parameter directions of every B-spline surface reversed, or u and v exchanged, with every pcurve
// on it mapped by the matching affine map of the parameter plane (a mirror), the face reversed
// so that its material side stays where it was.
class ReparameterizeSurfaces : public BRepTools_Modification {
 public:
  enum class Mode { reverse_u, reverse_v, swap_uv };
  explicit ReparameterizeSurfaces(Mode mode) : mode_(mode) {}

  Standard_Boolean NewSurface(const TopoDS_Face& F, Handle(Geom_Surface)& S, TopLoc_Location& L, Standard_Real& tol,
                              Standard_Boolean& rev_wires, Standard_Boolean& rev_face) override {
    Handle(Geom_BSplineSurface) basis = bspline_of(F, L);
    if (basis.IsNull()) return Standard_False;
    Handle(Geom_BSplineSurface) copy = Handle(Geom_BSplineSurface)::DownCast(basis->Copy());
    if (mode_ == Mode::reverse_u) copy->UReverse();
    else if (mode_ == Mode::reverse_v) copy->VReverse();
    else copy->ExchangeUV();
    S = copy;
    tol = BRep_Tool::Tolerance(F);
    rev_wires = Standard_False;
    rev_face = Standard_True;  // each of the three maps flips Su × Sv
    return Standard_True;
  }
  Standard_Boolean NewCurve(const TopoDS_Edge&, Handle(Geom_Curve)&, TopLoc_Location&, Standard_Real&) override {
    return Standard_False;
  }
  Standard_Boolean NewPoint(const TopoDS_Vertex&, gp_Pnt&, Standard_Real&) override { return Standard_False; }
  Standard_Boolean NewCurve2d(const TopoDS_Edge& E, const TopoDS_Face& F, const TopoDS_Edge&, const TopoDS_Face&,
                              Handle(Geom2d_Curve)& C, Standard_Real& tol) override {
    TopLoc_Location L;
    Handle(Geom_BSplineSurface) basis = bspline_of(F, L);
    if (basis.IsNull()) return Standard_False;
    double first = 0, last = 0;
    Handle(Geom2d_Curve) pcurve = BRep_Tool::CurveOnSurface(E, F, first, last);
    if (pcurve.IsNull()) return Standard_False;
    gp_Trsf2d mirror;
    double u1 = 0, u2 = 0, v1 = 0, v2 = 0;
    basis->Bounds(u1, u2, v1, v2);
    if (mode_ == Mode::reverse_u) mirror.SetMirror(gp_Ax2d(gp_Pnt2d(0.5 * (u1 + u2), 0), gp_Dir2d(0, 1)));
    else if (mode_ == Mode::reverse_v) mirror.SetMirror(gp_Ax2d(gp_Pnt2d(0, 0.5 * (v1 + v2)), gp_Dir2d(1, 0)));
    else mirror.SetMirror(gp_Ax2d(gp_Pnt2d(0, 0), gp_Dir2d(1, 1)));
    C = Handle(Geom2d_Curve)::DownCast(pcurve->Transformed(mirror));
    tol = BRep_Tool::Tolerance(E);
    return Standard_True;
  }
  Standard_Boolean NewParameter(const TopoDS_Vertex&, const TopoDS_Edge&, Standard_Real&, Standard_Real&) override {
    return Standard_False;
  }
  GeomAbs_Shape Continuity(const TopoDS_Edge& E, const TopoDS_Face& F1, const TopoDS_Face& F2, const TopoDS_Edge&,
                           const TopoDS_Face&, const TopoDS_Face&) override {
    return BRep_Tool::Continuity(E, F1, F2);
  }

 private:
  static Handle(Geom_BSplineSurface) bspline_of(const TopoDS_Face& F, TopLoc_Location& L) {
    Handle(Geom_Surface) surface = BRep_Tool::Surface(F, L);
    if (auto trimmed = Handle(Geom_RectangularTrimmedSurface)::DownCast(surface); !trimmed.IsNull())
      surface = trimmed->BasisSurface();
    return Handle(Geom_BSplineSurface)::DownCast(surface);
  }
  Mode mode_;
};

Result<void> reparameterize(const AttackInput& in, const fs::path& out, ReparameterizeSurfaces::Mode mode) {
  return shape_attack(in, out, [mode](const TopoDS_Shape& shape) -> Result<TopoDS_Shape> {
    Handle(ReparameterizeSurfaces) modification = new ReparameterizeSurfaces(mode);
    BRepTools_Modifier modifier(shape, modification);
    if (!modifier.IsDone()) return fail(Errc::internal, "BRepTools_Modifier failed");
    return modifier.ModifiedShape(shape);
  });
}
Result<void> reverse_u(const AttackInput& in, const fs::path& out) {
  return reparameterize(in, out, ReparameterizeSurfaces::Mode::reverse_u);
}
Result<void> reverse_v(const AttackInput& in, const fs::path& out) {
  return reparameterize(in, out, ReparameterizeSurfaces::Mode::reverse_v);
}
Result<void> swap_uv(const AttackInput& in, const fs::path& out) {
  return reparameterize(in, out, ReparameterizeSurfaces::Mode::swap_uv);
}

/// The located-free faces of `shape` whose (unwrapped) surface is a B-spline, each TShape once.
std::vector<TopoDS_Face> bspline_faces(const TopoDS_Shape& shape) {
  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  std::vector<TopoDS_Face> out;
  std::set<const void*> seen;
  for (int i = 1; i <= faces.Extent(); ++i) {
    const TopoDS_Face face = TopoDS::Face(faces(i));
    if (!seen.insert(face.TShape().get()).second) continue;
    TopLoc_Location L;
    Handle(Geom_Surface) surface = BRep_Tool::Surface(face, L);
    if (auto trimmed = Handle(Geom_RectangularTrimmedSurface)::DownCast(surface); !trimmed.IsNull())
      surface = trimmed->BasisSurface();
    if (!Handle(Geom_BSplineSurface)::DownCast(surface).IsNull()) out.push_back(face);
  }
  return out;
}

Result<void> delete_faces(const AttackInput& in, const fs::path& out, double share) {
  const std::uint64_t seed = in.seed;
  return shape_attack(in, out, [share, seed](const TopoDS_Shape& shape) -> Result<TopoDS_Shape> {
    std::vector<TopoDS_Face> faces = bspline_faces(shape);
    std::mt19937_64 rng(seed);
    std::shuffle(faces.begin(), faces.end(), rng);
    const auto count = std::size_t(std::llround(share * double(faces.size())));
    Handle(BRepTools_ReShape) reshape = new BRepTools_ReShape();
    for (std::size_t i = 0; i < count; ++i) reshape->Remove(faces[i]);
    return reshape->Apply(shape);
  });
}
Result<void> delete10(const AttackInput& in, const fs::path& out) { return delete_faces(in, out, 0.10); }
Result<void> delete25(const AttackInput& in, const fs::path& out) { return delete_faces(in, out, 0.25); }
Result<void> delete40(const AttackInput& in, const fs::path& out) { return delete_faces(in, out, 0.40); }

/// A share of the marked B-spline surface entities (those whose text differs from the
/// original's) replaced by the original's text for the same #id, with the 2-D curves of the
/// pcurves on them, which the splice rewrote too.
Result<void> unmark_faces(const AttackInput& in, const fs::path& out, double share) {
  auto marked = step::scan_file(in.marked);
  if (!marked) return Unexpected(marked.error());
  auto original = step::scan_file(in.original);
  if (!original) return Unexpected(original.error());
  const auto changed = [&](std::uint64_t id) {
    const step::InstanceRecord* a = marked->find(id);
    const step::InstanceRecord* b = original->find(id);
    return a && b && marked->text(*a) != original->text(*b);
  };
  std::vector<std::uint64_t> surfaces;
  std::map<std::uint64_t, std::vector<std::uint64_t>> pcurve_curves;  // surface id -> 2-D curve ids
  for (const step::InstanceRecord& instance : marked->instances()) {
    if (!changed(instance.id)) continue;
    if (!step::is_bspline_with_knots(*marked, instance)) continue;
    auto view = step::view_bspline(*marked, instance);
    if (view && view->kind == step::BsplineKind::surface) surfaces.push_back(instance.id);
  }
  for (const step::InstanceRecord& instance : marked->instances()) {
    if (marked->type_name(instance) != "PCURVE") continue;
    auto parsed = step::parse_instance(*marked, instance);
    if (!parsed || parsed->records.empty() || parsed->records[0].params.size() < 3) continue;
    const auto& params = parsed->records[0].params;
    if (params[1].kind != step::Param::Kind::ref || params[2].kind != step::Param::Kind::ref) continue;
    const step::InstanceRecord* rep = marked->find(params[2].ref);
    if (!rep) continue;
    auto rep_parsed = step::parse_instance(*marked, *rep);
    if (!rep_parsed || rep_parsed->records.empty() || rep_parsed->records[0].params.size() < 2) continue;
    for (const step::Param& item : rep_parsed->records[0].params[1].items)
      if (item.kind == step::Param::Kind::ref && changed(item.ref)) pcurve_curves[params[1].ref].push_back(item.ref);
  }
  std::sort(surfaces.begin(), surfaces.end());
  std::mt19937_64 rng(in.seed);
  std::shuffle(surfaces.begin(), surfaces.end(), rng);
  const auto count = std::size_t(std::llround(share * double(surfaces.size())));
  std::set<std::uint64_t> revert;
  for (std::size_t i = 0; i < count; ++i) {
    revert.insert(surfaces[i]);
    for (std::uint64_t curve : pcurve_curves[surfaces[i]]) revert.insert(curve);
  }
  const std::string text = transform_instances(*marked, [&](const step::InstanceRecord& instance) {
    if (revert.count(instance.id)) return std::string(original->text(*original->find(instance.id)));
    return std::string(marked->text(instance));
  });
  return write_bytes(out, text);
}
Result<void> unmark10(const AttackInput& in, const fs::path& out) { return unmark_faces(in, out, 0.10); }
Result<void> unmark25(const AttackInput& in, const fs::path& out) { return unmark_faces(in, out, 0.25); }
Result<void> unmark40(const AttackInput& in, const fs::path& out) { return unmark_faces(in, out, 0.40); }

}  // namespace

Result<void> write_instanced(const fs::path& part, const fs::path& out, int copies) {
  auto shape = read_shape(part);
  if (!shape) return Unexpected(shape.error());
  return guarded("instanced", [&]() -> Result<void> {
    Handle(TDocStd_Document) doc = new_document();
    Handle(XCAFDoc_ShapeTool) tool = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
    const TDF_Label label = tool->AddShape(*shape, false);
    const TDF_Label assembly = tool->NewShape();
    for (int i = 0; i < copies; ++i) {
      gp_Trsf place;
      if (i > 0) place.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(1.0 + i, 0.5 * i, 1.0)), 0.9 * i);
      place.SetTranslationPart(gp_Vec(150.0 * i, -60.0 * i, 25.0 * i * i));
      tool->AddComponent(assembly, label, TopLoc_Location(place));
    }
    tool->UpdateAssemblies();
    auto r = write_document(doc, out, true);
    doc->Close();
    return r;
  });
}

Result<std::string> renumber_text(const std::string& bytes, std::uint64_t seed) {
  auto file = step::scan(bytes);
  if (!file) return Unexpected(file.error());
  // A random bijection onto 1..N (seeded), so ids keep no trace of the old numbering.
  std::vector<std::uint64_t> fresh(file->instances().size());
  std::iota(fresh.begin(), fresh.end(), std::uint64_t{1});
  std::mt19937_64 rng(seed);
  std::shuffle(fresh.begin(), fresh.end(), rng);
  std::unordered_map<std::uint64_t, std::uint64_t> map;
  for (std::size_t i = 0; i < fresh.size(); ++i) map.emplace(file->instances()[i].id, fresh[i]);
  bool dangling = false;
  std::string out = transform_instances(*file, [&](const step::InstanceRecord& instance) {
    return rewrite_tokens(file->text(instance), [&](Token kind, std::string_view token) {
      if (kind != Token::ref) return std::string(token);
      const auto it = map.find(std::strtoull(std::string(token.substr(1)).c_str(), nullptr, 10));
      if (it == map.end()) {
        dangling = true;
        return std::string(token);
      }
      return "#" + std::to_string(it->second);
    });
  });
  if (dangling) return fail(Errc::parse_error, "a reference to an instance that does not exist");
  return out;
}

Result<std::string> reverse_text(const std::string& bytes) {
  auto file = step::scan(bytes);
  if (!file) return Unexpected(file.error());
  const std::string newline(file->newline());
  std::string out;
  std::size_t at = 0;
  for (std::uint32_t s = 0; s < file->data_sections().size(); ++s) {
    const step::DataSection& section = file->data_sections()[s];
    std::vector<const step::InstanceRecord*> in_section;
    for (const step::InstanceRecord& instance : file->instances())
      if (instance.section == s) in_section.push_back(&instance);
    out.append(bytes, at, section.header_end - at);
    for (auto it = in_section.rbegin(); it != in_section.rend(); ++it) {
      out += newline;
      out += file->text(**it);
    }
    out += newline;
    at = section.endsec_begin;
  }
  out.append(bytes, at, std::string::npos);
  return out;
}

Result<std::string> round_reals_text(const std::string& bytes, int digits) {
  auto file = step::scan(bytes);
  if (!file) return Unexpected(file.error());
  return transform_instances(*file, [&](const step::InstanceRecord& instance) {
    return rewrite_tokens(file->text(instance), [&](Token kind, std::string_view token) {
      if (kind != Token::real) return std::string(token);
      const double x = std::strtod(std::string(token).c_str(), nullptr);
      char buffer[40];
      std::snprintf(buffer, sizeof buffer, "%.*E", digits - 1, x);  // always a valid Part 21 REAL
      return std::string(buffer);
    });
  });
}

const std::vector<Attack>& all_attacks() {
  static const std::vector<Attack> attacks = {
      {"reexport12", "OCCT STEPControl_Writer re-export, default reals (12-13 digits)", reexport12},
      {"reexport17", "OCCT STEPControl_Writer re-export, 17 digits (\"%#.17G\")", reexport17},
      {"xde", "XDE re-export (STEPCAFControl_Reader/Writer, default reals)", reexport_xde},
      {"iges", "STEP -> IGES -> STEP (IGESControl, faces mode; STEP written with 17 digits)", iges_roundtrip},
      {"renumber", "every entity id renumbered (random bijection onto 1..N), references rewritten", renumber},
      {"reverse", "entity order reversed in the DATA section (ids kept)", reverse_order},
      {"similarity", "rotation + translation + scale 1/25.4 (mm -> inch) of the whole model", similarity},
      {"assembly", "the part placed as a located component in a new XDE assembly", new_assembly},
      {"renorm", "every knot vector mapped affinely onto [0,1] in the text (knots only)", renormalize},
      {"reverse_u", "u direction of every B-spline surface reversed (poles, knots, pcurves)", reverse_u},
      {"reverse_v", "v direction of every B-spline surface reversed (poles, knots, pcurves)", reverse_v},
      {"swap_uv", "u and v of every B-spline surface exchanged (pcurves mirrored)", swap_uv},
      {"round10", "every REAL rounded to 10 significant digits", round10},
      {"round8", "every REAL rounded to 8 significant digits", round8},
      {"round6", "every REAL rounded to 6 significant digits", round6},
      {"delete10", "10 % of the B-spline faces deleted (BRepTools_ReShape)", delete10},
      {"delete25", "25 % of the B-spline faces deleted", delete25},
      {"delete40", "40 % of the B-spline faces deleted", delete40},
      {"unmark10", "10 % of the marked surfaces replaced by the original's entities", unmark10},
      {"unmark25", "25 % of the marked surfaces replaced by the original's entities", unmark25},
      {"unmark40", "40 % of the marked surfaces replaced by the original's entities", unmark40},
  };
  return attacks;
}

const Attack* find_attack(const std::string& id) {
  for (const Attack& attack : all_attacks())
    if (attack.id == id) return &attack;
  return nullptr;
}

}  // namespace knotmark::robust
