// CAD parameters of boundary mesh vertices, shared by the target computation (targets.cpp) and
// the sliding of folding targets (slide_targets.cpp). Private to the curving module.
#pragma once

#include <Eigen/Core>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/mesh.h"

namespace curvemesh {
namespace detail {

/// Curve parameter of vertex v on CAD edge `edge` (its vertex_on param when it lies on that edge,
/// else its projection).
double vertex_t(const TetMesh& mesh, const CadModel& model, int edge, int v);

/// uv of vertex v on `face`, near `hint` when given (seams: the representative closest to it):
/// its own param inside the face, the pcurve of its CAD edge, or its projection.
bool vertex_uv(const TetMesh& mesh, const CadModel& model, int face, int v, const Eigen::Vector2d* hint,
               Eigen::Vector2d* uv);

/// uv of the endpoints of mesh edge (a, b) on `face`, the second taken near the first (so a seam
/// crossing is unwrapped); a vertex inside the face is taken first.
void edge_uvs(const TetMesh& mesh, const CadModel& model, int face, int a, int b, Eigen::Vector2d* ua,
              Eigen::Vector2d* ub);

/// Whether `fp`, the projection of `from` onto `face`, is a true orthogonal one within `limit`: it
/// moves the point along the surface normal. A projection clamped to the face's trimming boundary
/// (the point is outside the trimmed domain) or stuck at a singular point moves it sideways
/// (tangential part > half the move): rejected. Moves below 1e-9 x `length` are accepted.
bool normal_projection(const CadModel& model, int face, const Eigen::Vector3d& from, const FacePoint& fp,
                       double limit, double length);

/// The parameter interval of mesh edge (a, b) on CAD edge `edge`; on a closed curve the shorter arc
/// (tb may then exceed the range by one period).
struct CurveSpan {
  double ta = 0, tb = 0;
  Eigen::Vector2d range = Eigen::Vector2d::Zero();
  bool closed = false;
  /// Parameter at fraction s of the span, wrapped back into the range.
  double at(double s) const;
};
CurveSpan curve_span(const TetMesh& mesh, const CadModel& model, int edge, int a, int b);

}  // namespace detail
}  // namespace curvemesh
