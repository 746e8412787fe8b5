// Geometric fidelity of a curved mesh's boundary against the CAD model.
//
//  - Nodes: distance of every boundary node (node_dim 0, 1, 2) to its CAD vertex / edge / face,
//    by a projection started from the node's own parameters (node_param) when the mesh has them;
//    one that does not come back within 1e-10 x diagonal is redone without them (a global search).
//  - Triangles: distance to the CAD face (boundary_face) of points sampled inside every curved boundary
//    triangle, and the same for the straight triangle through its corners, for comparison.
//    Within the CAD's own tolerance: where a face's trimming curves stop short of a 3D edge that a
//    triangle's nodes are on, the untrimmed surface counts up to that gap from the trimmed face
//    (a sample there reads at least its distance to the face grown by the gap).
// Sample points: the interior points of the degree-n barycentric lattice (n = sample_degree;
// n = 6 gives 10 points per triangle, the centroid and the points a sixth of the way in from the
// corners and edges; none is a node, where the deviation is the node's). Each curved sample's
// foot is searched from the P2 interpolation of the nodes' (u, v) on the face (the P2 face is
// that map), the straight sample's from the curved one's, by a FaceProjector per face and chunk.
// Distances are in model units; *_rel divides by the CAD bounding-box diagonal.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/mesh.h"

namespace curvemesh {

struct FidelityOptions {
  int sample_degree = 6;  // >= 3; interior lattice points per triangle: (n-1)(n-2)/2
  int threads = 0;        // 0 = hardware concurrency; results do not depend on it
};

struct FidelityReport {
  long nodes_checked = 0;        // nodes with node_dim 0..2
  long triangles_checked = 0;
  double max_node_distance = 0;  // model units
  double max_node_distance_rel = 0;
  double max_curved_deviation = 0;  // over all sample points of all curved triangles
  double max_curved_deviation_rel = 0;
  double mean_curved_deviation_rel = 0;  // mean over triangles of each triangle's max
  double max_straight_deviation = 0;     // same samples on the straight triangles
  double max_straight_deviation_rel = 0;
  double mean_straight_deviation_rel = 0;
  /// max over triangles of (curved deviation / straight deviation), among triangles whose straight
  /// deviation exceeds 1e-9 x diagonal: how much closer curving brought the worst one (1 = no gain).
  double max_triangle_deviation_ratio = 0;
  int worst_node = -1;            // node with the largest distance
  int worst_triangle = -1;        // triangle with the largest curved deviation
  Eigen::VectorXd node_distance;  // #N, 0 for interior nodes (dim 3)
  Eigen::VectorXd triangle_curved_deviation;    // #F, max over samples
  Eigen::VectorXd triangle_straight_deviation;  // #F
};

/// Measures `mesh` (nodes, boundary_triangles, boundary_face, node_dim, node_entity) against `model`.
/// Throws Error(Stage::quality, ExitCode::curving) on inconsistent sizes or CAD ids out of range.
FidelityReport geometric_fidelity(const CadModel& model, const QuadraticTetMesh& mesh,
                                  const FidelityOptions& options = {});
/// The same for an order-p mesh (its triangles' Lagrange shape functions; P2 gives the same
/// figures as above up to rounding).
FidelityReport geometric_fidelity(const CadModel& model, const HighOrderTetMesh& mesh,
                                  const FidelityOptions& options = {});

/// The Lagrange shape functions of a triangle of order p >= 2 at barycentric λ (corners first, in
/// the mesh's triangle node order).
using TriangleShapeFunctions = std::function<Eigen::VectorXd(const Eigen::Vector3d&)>;
TriangleShapeFunctions triangle_shape_functions(int order);

/// One boundary triangle on its own: its nodes (rows in the mesh's triangle node order), their CAD
/// tags and parameters (node_param with 0 rows: none), its CAD face.
struct BoundaryTriangle {
  int face = 0;
  Points nodes;
  Tags node_dim, node_entity;
  Params node_param;
};
struct TriangleDeviation {
  double curved = 0;    // max over the samples of the curved triangle's distance to its CAD face
  double straight = 0;  // ... of the straight one's (0 unless asked for)
};
/// The deviation geometric_fidelity measures for one triangle (its triangle_curved_deviation and
/// triangle_straight_deviation), with `projector` of its face and the given samples
/// (triangle_sample_points): for a stage that measures a few triangles many times (the optimiser).
TriangleDeviation boundary_triangle_deviation(const CadModel& model, const FaceProjector& projector,
                                              const BoundaryTriangle& triangle, const TriangleShapeFunctions& weights,
                                              const Eigen::Matrix<double, Eigen::Dynamic, 3>& samples,
                                              bool with_straight = false);

/// Point at barycentric `lambda` of the P2 triangle with Lagrange nodes `x` (6 by 3, internal order).
Eigen::Vector3d p2_triangle_point(const Eigen::Matrix<double, 6, 3>& x, const Eigen::Vector3d& lambda);
/// Point at barycentric `lambda` of the straight triangle through the corners x.row(0..2).
Eigen::Vector3d straight_triangle_point(const Eigen::Matrix<double, 6, 3>& x, const Eigen::Vector3d& lambda);

/// Fills the counts, maxima, means and worst ids of `report` from its per-node (node_distance) and
/// per-triangle arrays; only the nodes listed in `measured` count. `diagonal` scales the *_rel fields.
void summarize_fidelity(FidelityReport& report, const std::vector<int>& measured, double diagonal);

/// The barycentric sample points used above: #S by 3, interior points of the degree-n lattice.
Eigen::Matrix<double, Eigen::Dynamic, 3> triangle_sample_points(int degree);

}  // namespace curvemesh
