#pragma once
// Internal: the primitives of a shape with their OCCT handles, in slot order (docs/brep.md).

#include <Geom2d_Curve.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>

#include <optional>
#include <vector>

#include "brep/similarity.h"
#include "knotmark/brep.h"

namespace knotmark::brep {

/// One markable primitive: a shared Geom handle and the unlocated faces or edges that use it.
/// An edge as seen from one face (unlocated face; the edge keeps its location inside it).
struct EdgeUse {
  TopoDS_Edge edge;
  TopoDS_Face face;
};

struct Primitive {
  PrimitiveKind kind = PrimitiveKind::surface;
  Handle(Geom_BSplineSurface) surface;
  Handle(Geom_BSplineCurve) curve;
  std::vector<TopoDS_Face> faces;  ///< surfaces: every face TShape on it (unlocated)
  std::vector<TopoDS_Edge> edges;  ///< curves: every edge TShape on it (as first seen in a face)
  std::vector<EdgeUse> uses;       ///< surfaces: all edges of its faces; curves: all faces of its edges
};

struct Model {
  std::vector<Primitive> primitives;  ///< parallel to survey.record.primitives
  Survey survey;
};

/// The basis of a trimmed surface or curve (Geom_RectangularTrimmedSurface, Geom_TrimmedCurve,
/// Geom2d_TrimmedCurve, nested or not); any other geometry as it is.
Handle(Geom_Surface) unwrap(Handle(Geom_Surface) s);
Handle(Geom_Curve) unwrap(Handle(Geom_Curve) c);
Handle(Geom2d_Curve) unwrap(Handle(Geom2d_Curve) c);

/// Fails with invalid_argument on a null shape. Throws Standard_Failure (callers are guarded).
Result<Model> discover(const TopoDS_Shape& shape, const OffsetCode& code = {});

/// Fills PrimitiveRecord::instances of `model`'s record (parallel to model.primitives) with the
/// distinct locations under which `shape` places each primitive's faces or edges, when there are
/// at least two different locations in all (an assembly); leaves them empty otherwise.
void record_instances(const TopoDS_Shape& shape, Model& model);

/// The model size rule: the diagonal of the exact geometric bounding box (no triangulation,
/// no tolerances), so that it is the same for a cover and its re-read.
double model_size(const TopoDS_Shape& shape);

/// The cover-side record of a primitive (fingerprint, orientation, knots, weights, samples).
PrimitiveRecord record_of(const Primitive& p, double model_size);

/// Knots and weights of a primitive in plain values.
KnotVector u_knots(const Geom_BSplineSurface& s);
KnotVector v_knots(const Geom_BSplineSurface& s);
KnotVector knots_of(const Geom_BSplineCurve& c);
WeightGrid weights_of(const Geom_BSplineSurface& s);
WeightGrid weights_of(const Geom_BSplineCurve& c);

/// Two poles closer than this are one: the closure test of ShapeCustom_Surface::ConvertToPeriodic
/// (Precision::Confusion()), which the STEP reader applies on re-read.
inline constexpr double closure_tolerance = 1e-7;

/// A closed, non-periodic surface direction repeats its first pole row as its last; the STEP
/// reader drops that row when it makes the direction periodic (docs/brep.md, "Closed directions"),
/// so nets, pole counts and weights are compared without it.
struct RepeatedRows {
  bool u = false, v = false;
};
RepeatedRows repeated_rows(const Geom_BSplineSurface& s);
WeightGrid without_repeated(const WeightGrid& g, RepeatedRows r);
/// The pole counts along u and v without the repeated rows, of a surface or of its record.
struct PoleCounts {
  std::size_t u = 0, v = 0;
};
PoleCounts distinct_pole_counts(const Geom_BSplineSurface& s);
PoleCounts distinct_pole_counts(const PrimitiveRecord& r);

/// Nets within this fraction of the model size (poles) or of 1 (normalised knots, relative
/// weights) are the same net to extraction: a re-export rounding every real to 6 significant
/// digits moves a value by up to 5e-7 of the model size, and a registered suspect adds its fit's error.
inline constexpr double net_match_tolerance_rel = 1e-5;

/// A pole-grid symmetry: swap u/v, then reverse the (new) u, then the (new) v.
struct Symmetry {
  bool swap = false, reverse_u = false, reverse_v = false;
  static Symmetry from_bits(unsigned bits) { return {bool(bits & 1u), bool(bits & 2u), bool(bits & 4u)}; }
};

/// The fingerprint data of one net, under every symmetry: which orientations reach the minimum.
struct NetPrint {
  Fingerprint fingerprint{};
  std::vector<std::uint8_t> orientations;  ///< all symmetries giving the canonical form; first = recorded
  std::vector<std::array<double, 3>> samples;  ///< canonical sample poles
};
NetPrint print_surface(const Geom_BSplineSurface& s, double model_size);
NetPrint print_curve(const Geom_BSplineCurve& c, double model_size);

/// Sample poles of a net seen under symmetry `bits` (for the tolerant fallback).
std::vector<std::array<double, 3>> samples_under(const Geom_BSplineSurface& s, unsigned bits);
std::vector<std::array<double, 3>> samples_under(const Geom_BSplineCurve& c, unsigned bits);

/// Where cover direction `dir` lies in the stego net, given both recorded orientations.
struct DirectionMatch {
  Direction stego_dir = Direction::u;
  bool reversed = false;
};
DirectionMatch match_direction(PrimitiveKind kind, std::uint8_t cover_orientation,
                               std::uint8_t stego_orientation, Direction cover_dir);
/// The stego weights rearranged into the cover's layout (rows along the cover's u).
WeightGrid weights_in_cover_layout(const WeightGrid& stego, PrimitiveKind kind, std::uint8_t cover_orientation,
                                   std::uint8_t stego_orientation);

/// A knot vector traversed backwards, negated (an affine image, which fit_map ignores).
KnotVector reversed(const KnotVector& k);

/// One matched primitive of a suspect.
struct Match {
  std::size_t stego_index = 0;
  std::vector<std::uint8_t> stego_orientations;  ///< candidates (several for a symmetric net)
  bool by_fingerprint = true;                    ///< false: found by the tolerant fallback
};
/// Matches record primitives to `stego`'s B-spline primitives (fingerprint first, then nearest
/// sample poles within a tolerance); nullopt for a record primitive with no counterpart.
struct StegoNets {
  std::vector<Handle(Geom_BSplineSurface)> surfaces;
  std::vector<Handle(Geom_BSplineCurve)> curves;
  std::vector<std::array<double, 3>> anchors;  ///< surfaces then curves, as PrimitiveRecord::anchor
  /// Surfaces then curves: the distinct locations of the net's faces or edges in the shape (as
  /// PrimitiveRecord::instances), for matching an assembly in the model's frame.
  std::vector<std::vector<std::array<double, 12>>> placements;
};
/// Instance `instance` (index into PrimitiveRecord::instances) of record primitive `primitive`,
/// found at suspect net `stego_index` under that net's placement `placement` (index into
/// StegoNets::placements; 0 for a net without placements, which sits where it is).
struct InstancePair {
  std::size_t primitive = 0, instance = 0, stego_index = 0, placement = 0;
  std::vector<std::uint8_t> orientations;  ///< as Match::stego_orientations
};
/// A placement (row-major 3×4, as PrimitiveRecord::instances) as a similarity; its scale is the
/// length of its first column (an assembly location is rigid, scale 1).
Similarity similarity_of(const std::array<double, 12>& placement);
/// a ∘ b: first b, then a.
Similarity compose(const Similarity& a, const Similarity& b);
/// Whether net `index` of `nets` (surfaces, then curves) has the kind, degrees and pole counts of
/// `r` (without repeated rows; a surface's directions in either order).
bool same_structure(const PrimitiveRecord& r, const StegoNets& nets, std::size_t index);
/// PrimitiveRecord::anchor of a set of unlocated faces or edges.
std::array<double, 3> anchor_of(const std::vector<TopoDS_Shape>& shapes);
/// Every B-spline surface and curve of `shape` (each handle once), markable or not.
StegoNets all_nets(const TopoDS_Shape& shape);
/// A suspect moved or rescaled as a whole is registered first; a symmetric part gives several
/// equally good registrations (`*choices` of them, 1 if none was needed), and `choice` selects
/// one, best guess first: only the mark's MAC can tell which is right. `registration`, when
/// given, receives the chosen first-round registration (cover frame → suspect frame), or nullopt
/// when the nets paired without one. For an assembly (PrimitiveRecord::instances filled), the
/// suspect is registered first in the model's frame, each occurrence of a primitive expected at
/// T · L_i, and the registration is then that of the model's frame; a primitive matches the first
/// of its occurrences found (the mark is the same in every copy).
///
/// `instances`, when given, receives every assembly occurrence that the model-frame pass paired
/// (all of them, not only the first per primitive), so that verify can count a primitive's other
/// instances as present and learn where the suspect's instances sit in the cover.
std::vector<std::optional<Match>> match(const CoverRecord& record, const StegoNets& nets, std::size_t choice = 0,
                                        std::size_t* choices = nullptr,
                                        std::optional<Similarity>* registration = nullptr,
                                        std::vector<InstancePair>* instances = nullptr);

/// At most this many of match's equally good registrations of a moved symmetric suspect are tried
/// (each is one more MAC check: the chance of a false mark stays ~8·2^-64).
inline constexpr std::size_t max_registration_choices = 8;

}  // namespace knotmark::brep

namespace knotmark::brep {

/// One direction of a matched stego primitive read against its record.
struct DirectionReading {
  MapFit fit;
  DirectionMatch where;
  Interval stego_domain;  ///< the stego direction's own parameter range
};
/// Errors: too_few_knots / invalid_argument for a different knot structure (an "unmatched"
/// primitive), not_mobius_image, and the other fit_map errors.
/// The fit tolerance follows the precision the stego's knots and weights carry (fit_tolerance),
/// capped at a fraction of one bin of `code`.
Result<DirectionReading> read_direction(const PrimitiveRecord& cover, Direction dir, const StegoNets& nets,
                                        std::size_t stego_index, std::uint8_t stego_orientation,
                                        const OffsetCode& code = {});
/// The stego parameter of a cover-direction parameter s = g(u) given by a reading (undoes the
/// renormalisation and reversal that fit_map ignores).
double stego_parameter(const DirectionReading& r, const KnotVector& cover_direction, double s);

}  // namespace knotmark::brep
