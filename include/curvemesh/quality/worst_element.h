// Where the worst curved element is, and the CAD feature it sits at: users compare meshes on the
// worst element, and when it stays poor the reason is usually the geometry (two faces meeting at a
// small angle along a CAD edge, two curves meeting at a small angle at a CAD vertex).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/mesh.h"

namespace curvemesh {

struct WorstElement {
  int tet = -1;                 // element with the smallest scaled Jacobian
  double scaled_jacobian = 1;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of its corners, model units
  /// CAD edges its nodes lie on, with the angle between the two faces along the edge there (the
  /// angle of their outward normals, so 0 where they join smoothly; < 0 when not two faces).
  std::vector<std::pair<int, double>> cad_edges;
  /// CAD vertices among its corners, with the smallest face corner angle there (face_corner_angle_deg).
  std::vector<std::pair<int, double>> cad_vertices;
  std::vector<int> cad_faces;   // CAD faces its boundary nodes lie on, increasing
};

/// One line: "worst element 12 (S_J 0.19) at (x, y, z); CAD edge 7 (face normals 171 deg), vertex 3 (corner 4 deg)".
std::string worst_element_line(const WorstElement& w);

/// The worst of `mesh`'s elements by `scaled_jacobian` (#T) and its CAD surroundings.
WorstElement locate_worst_element(const CadModel& model, const QuadraticTetMesh& mesh,
                                  const Eigen::VectorXd& scaled_jacobian);

}  // namespace curvemesh
