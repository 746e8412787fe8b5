// Distances to the nearest CAD face, for meshes whose CAD tags are not ours (e.g. Gmsh's own
// entity numbering): every point is measured against all faces of the model.
//
// Exact nearest face (up to project_to_face's accuracy) without trying every face: each face has a
// conservative bounding box (BRepBndLib over its trimmed parameter box, enlarged by 1e-7 · diagonal);
// faces are tried by increasing box distance and the search stops once the next box is farther
// than the best projection found. Slower than geometric_fidelity (fidelity.h), fine for a checker.
#pragma once

#include <Eigen/Core>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/quality/fidelity.h"

namespace curvemesh {

/// Conservative axis-aligned boxes of the model's faces: row f-1 is face f. #faces by 3 each.
struct FaceBoxes {
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> lo, hi;
};

/// Builds the boxes once per model (cost ~ #faces small OCCT calls).
/// Throws Error(Stage::quality, ExitCode::curving) if OCCT fails on a face.
FaceBoxes face_boxes(const CadModel& model);

struct NearestFacePoint {
  int face = 0;                        // 1-based; 0 when the model has no face
  double distance = 0;                 // model units
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // closest point on that face
};

/// The closest point of `p` on any face. `hint` (1-based, 0 = none) is tried first, which only
/// speeds the search up (a neighbour's face is a good hint); the result does not depend on it
/// except between faces at equal distance (e.g. a point on a shared edge).
NearestFacePoint nearest_face_point(const CadModel& model, const FaceBoxes& boxes, const Eigen::Vector3d& p,
                                    int hint = 0);

/// Boundary triangles given as 3 (straight) or 6 (P2, internal node order) node indices per row.
using TriangleNodes = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Geometric fidelity like geometric_fidelity(), but ignoring all CAD tags of the mesh:
///  - node_distance(i): distance of node i to the nearest face, for every node used by a triangle
///    (0 for others); nodes_checked counts those nodes;
///  - triangle_curved_deviation(f) / triangle_straight_deviation(f): max over the sample points
///    of the P2 triangle / of the straight triangle through its corners of the distance to the
///    nearest face (equal for 3-node triangles).
/// `nodes` #N by 3; `triangles` #F by 3 or 6. Relative values divide by model.info.bbox_diagonal.
/// Deterministic and independent of options.threads.
/// Throws Error(Stage::quality, ExitCode::usage) for a bad sample_degree or column count,
/// Error(Stage::quality, ExitCode::curving) for node indices out of range.
FidelityReport nearest_face_fidelity(const CadModel& model, const Points& nodes, const TriangleNodes& triangles,
                                     const FidelityOptions& options = {});

}  // namespace curvemesh
