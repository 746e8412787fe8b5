// cad: load a STEP or IGES model, heal it, close it into solids, and answer geometric queries.
//
// OpenCASCADE stays behind this header: a CadModel is an opaque handle plus plain facts.
// CAD ids are 1-based, in TopExp::MapShapes order over the final (healed, sewn, fused) shape,
// and are the tags used by every later stage.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "curvemesh/core/deadline.h"
#include "curvemesh/core/log.h"

namespace curvemesh {

struct OcctModel;  // defined in src/cad/occt_model.h, private to cad (OpenCASCADE types)

/// Options for load_cad. Tolerances are relative to the bounding-box diagonal.
struct CadOptions {
  /// Faces that do not form a closed shell are sewn at this tolerance (relative to the bbox diagonal).
  double sew_tolerance_rel = 1e-6;
  /// When sewing at sew_tolerance_rel leaves free edges, tolerances 10x larger each are tried up to
  /// max_sew_tolerance_rel (or the STEP file's own UNCERTAINTY_MEASURE_WITH_UNIT when larger, at
  /// most 1e-3 x diagonal); the first that closes every loose face is kept. False: only sew_tolerance_rel.
  bool sew_retries = true;
  double max_sew_tolerance_rel = 1e-4;
  /// Models whose shortest edge is below this share of the bounding-box diagonal are refused
  /// (a scale no mesher resolves in double precision; seen: coordinates scaled by 1e12 by mistake).
  double min_edge_ratio = 1e-9;
  /// Checked after reading and between sewing tolerances: Error(cad, meshing) once passed.
  Deadline deadline;
  /// Touching solids are fused (general fuse) so that they share their interface faces.
  bool fuse_solids = true;
  /// Keep every face, closed or not (--surface-only, 2D domains): the model is the file's solids and
  /// every sewn face (open shells and sheets included); no closed solid is needed and the volume is
  /// not integrated (0). Faces in no solid take their orientation in their shell.
  bool surface_only = false;
  /// Threads for the solids' volume integration (0: all cores); the result does not depend on it.
  int threads = 1;
};

/// Plain facts about a loaded model.
struct CadInfo {
  std::string path;
  std::string format;            // "step" or "iges"
  std::string units;             // length unit of the model as written in the file, e.g. "mm"
  double unit_in_meters = 1e-3;  // size of one model unit in meters
  int solids = 0;
  int faces = 0;
  int edges = 0;
  int vertices = 0;
  int free_edges = 0;            // after healing and sewing (0 for a closed model)
  bool sewn = false;             // faces had to be sewn into solids
  double sew_tolerance = 0;      // absolute sewing tolerance that closed them (model units; 0: not sewn)
  int sew_attempts = 0;          // sewings tried (1 + larger tolerances)
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d bbox_max = Eigen::Vector3d::Zero();
  double bbox_diagonal = 0;
  double volume = 0;             // sum of solid volumes (BRepGProp), model units^3
  double min_edge_length = 0;    // shortest non-degenerate CAD edge
  double fuse_seconds = 0;       // wall time of the general fuse of several solids (0: not fused)
};

/// A loaded, closed CAD model. Cheap to copy (shared, immutable).
struct CadModel {
  CadInfo info;
  std::shared_ptr<const OcctModel> occt;
};

/// Loads `path` (STEP .step/.stp or IGES .iges/.igs, any case; the content is checked too),
/// heals it with ShapeFix, sews face-only models into solids when they close at
/// options.sew_tolerance_rel * diagonal, and fuses touching solids.
/// Throws Error(Stage::cad, ExitCode::input) when the file is missing, unreadable, or yields
/// no closed solid (the message gives the number of free edges; with options.surface_only: no face).
CadModel load_cad(const std::string& path, const CadOptions& options, const Log& log);

// ---- geometric queries (thread-safe on a const model) -------------------------------------

/// A point on a CAD face with its surface parameters.
struct FacePoint {
  Eigen::Vector3d point;
  Eigen::Vector2d uv;
  double distance = 0;  // distance from the query point
};

/// A point on a CAD edge with its curve parameter.
struct EdgePoint {
  Eigen::Vector3d point;
  double t = 0;
  double distance = 0;
};

/// Orthogonal projection of `p` onto face `face` (1-based), searched near `uv_guess` when given.
/// Falls back to a global search when the local one fails.
FacePoint project_to_face(const CadModel& model, int face, const Eigen::Vector3d& p,
                          const Eigen::Vector2d* uv_guess = nullptr);

/// Local orthogonal projection of `p` onto the untrimmed surface of face `face`, by Newton from
/// `uv_guess` (within the surface's parameter box; the result may lie outside the trimmed face).
FacePoint project_to_surface(const CadModel& model, int face, const Eigen::Vector3d& p,
                             const Eigen::Vector2d& uv_guess);

/// project_to_face (with a guess) and project_to_surface on one face, for many nearby points:
/// the surface is evaluated through one OCCT adaptor that keeps the B-spline span it last used
/// (evaluating a Geom_BSplineSurface directly redoes de Boor's recursion at every call). Same
/// results as the two functions up to round-off; a local search that does not come back on the
/// trimmed face is handed to project_to_face. Not thread-safe: one per thread or per
/// parallel_for chunk (a chunk's results then do not depend on the thread count).
class FaceProjector {
 public:
  FaceProjector(const CadModel& model, int face);
  ~FaceProjector();
  FaceProjector(const FaceProjector&) = delete;
  FaceProjector& operator=(const FaceProjector&) = delete;
  int face() const { return face_; }
  FacePoint project_to_face(const Eigen::Vector3d& p, const Eigen::Vector2d& uv_guess) const;
  FacePoint project_to_surface(const Eigen::Vector3d& p, const Eigen::Vector2d& uv_guess) const;
  /// `uv` with each periodic parameter moved by whole periods to the copy nearest `ref`.
  Eigen::Vector2d unwrap_near(const Eigen::Vector2d& uv, const Eigen::Vector2d& ref) const;

 private:
  struct Impl;
  const CadModel& model_;
  int face_;
  std::unique_ptr<Impl> impl_;
};

/// Orthogonal projection of `p` onto edge `edge` (1-based), within the edge's parameter range.
EdgePoint project_to_edge(const CadModel& model, int edge, const Eigen::Vector3d& p,
                          const double* t_guess = nullptr);

/// Surface point at parameters `uv` of face `face`.
Eigen::Vector3d face_point(const CadModel& model, int face, const Eigen::Vector2d& uv);

/// Whether surface parameters `uv` lie on the trimmed face `face` (inside or on its boundary;
/// periodic parameters are brought into the face's range first).
bool uv_on_face(const CadModel& model, int face, const Eigen::Vector2d& uv);

/// Unit normal of face `face` at `uv`, pointing out of solid face_solids(face)[0]
/// (the face's orientation in that solid is taken into account). Surface triangles follow it.
Eigen::Vector3d face_normal(const CadModel& model, int face, const Eigen::Vector2d& uv);

/// Curve point at parameter `t` of edge `edge`.
Eigen::Vector3d edge_point(const CadModel& model, int edge, double t);

/// Parameter range [first, last] of edge `edge`.
Eigen::Vector2d edge_range(const CadModel& model, int edge);

/// Position of CAD vertex `vertex` (1-based).
Eigen::Vector3d vertex_point(const CadModel& model, int vertex);

/// Smallest angle (degrees) at CAD vertex `vertex` between two boundary edges of face `face` that
/// leave it, from their 3D tangents there: 0 where two curves meet tangentially (a cusp of the
/// face), 180 when fewer than two edges of the face leave the vertex. A seam edge counts once.
double face_corner_angle_deg(const CadModel& model, int face, int vertex);

/// Axis-aligned box of face `face` (OCCT's BRepBndLib, without enlarging it by the tolerances);
/// empty when OCCT cannot bound the face.
Eigen::AlignedBox3d face_bounding_box(const CadModel& model, int face);

/// When face `face` lies on a plane: its unit normal n (along face_normal) and offset d, as
/// (n, d) with n . x = d on the face. False for any other surface.
bool face_plane(const CadModel& model, int face, Eigen::Vector4d* plane);

/// The solids (1-based) that face `face` bounds: one for an outer face, two for an interface.
std::vector<int> face_solids(const CadModel& model, int face);

/// Ids of the edges bounding face `face`, each once (seams and degenerate edges included).
std::vector<int> face_edges(const CadModel& model, int face);

/// Whether edge `edge` is a seam of face `face` (the face lies on both of its sides).
bool edge_is_seam(const CadModel& model, int edge, int face);

/// Whether edge `edge` is degenerate (no 3D curve: a pole of a sphere, an apex of a cone).
bool edge_is_degenerate(const CadModel& model, int edge);

/// The largest OpenCASCADE tolerance of face `face`, its edges and its vertices (model units): how
/// far its edges' 3D curves and its vertices may lie from its surface.
double face_tolerance(const CadModel& model, int face);

/// The CAD vertices (1-based) at the ends of edge `edge`: two, one for a closed edge, none without.
std::vector<int> edge_vertices(const CadModel& model, int edge);

/// Parameters of CAD edge `edge` on face `face` (the edge's pcurve) at curve parameter `t`.
/// For a seam edge, `side` (0 or 1) selects which of the two pcurves.
Eigen::Vector2d edge_uv_on_face(const CadModel& model, int edge, int face, double t, int side = 0);

}  // namespace curvemesh
