#include "curvemesh/quality/worst_element.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "curvemesh/core/error.h"

namespace curvemesh {
namespace {

// The CAD faces of the boundary triangles using node `node` (rows of mesh.boundary_triangles).
std::vector<int> faces_at_node(const QuadraticTetMesh& mesh, int node) {
  std::vector<int> faces;
  if (mesh.boundary_face.size() != mesh.boundary_triangles.rows()) return faces;
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
    for (int k = 0; k < 6; ++k)
      if (mesh.boundary_triangles(f, k) == node) faces.push_back(mesh.boundary_face(f));
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  return faces;
}

// The angle in degrees between the outward normals of two faces at the point x near both.
double normal_angle_deg(const CadModel& model, int a, int b, const Eigen::Vector3d& x) {
  try {
    const FacePoint pa = project_to_face(model, a, x), pb = project_to_face(model, b, x);
    const Eigen::Vector3d na = face_normal(model, a, pa.uv), nb = face_normal(model, b, pb.uv);
    const double c = std::clamp(na.normalized().dot(nb.normalized()), -1.0, 1.0);
    return std::acos(c) * 180 / M_PI;
  } catch (const Error&) {
    return -1;
  }
}

}  // namespace

WorstElement locate_worst_element(const CadModel& model, const QuadraticTetMesh& mesh,
                                  const Eigen::VectorXd& scaled_jacobian) {
  WorstElement w;
  if (scaled_jacobian.size() == 0 || scaled_jacobian.size() != mesh.tets.rows()) return w;
  Eigen::Index t = 0;
  w.scaled_jacobian = scaled_jacobian.minCoeff(&t);
  w.tet = static_cast<int>(t);
  for (int k = 0; k < 4; ++k) w.centroid += 0.25 * mesh.nodes.row(mesh.tets(t, k)).transpose();
  if (mesh.node_dim.size() != mesh.nodes.rows()) return w;
  for (int k = 0; k < 10; ++k) {
    const int node = mesh.tets(t, k), dim = mesh.node_dim(node), entity = mesh.node_entity(node);
    if (dim == 3 || entity <= 0) continue;
    const std::vector<int> faces = faces_at_node(mesh, node);
    w.cad_faces.insert(w.cad_faces.end(), faces.begin(), faces.end());
    const Eigen::Vector3d x = mesh.nodes.row(node).transpose();
    if (dim == 1 && std::none_of(w.cad_edges.begin(), w.cad_edges.end(), [&](auto& e) { return e.first == entity; }))
      w.cad_edges.emplace_back(entity, faces.size() == 2 ? normal_angle_deg(model, faces[0], faces[1], x) : -1.0);
    if (dim == 0) {
      double narrowest = 180;
      for (int f : faces) {
        try {
          narrowest = std::min(narrowest, face_corner_angle_deg(model, f, entity));
        } catch (const Error&) {
        }
      }
      w.cad_vertices.emplace_back(entity, narrowest);
    }
  }
  std::sort(w.cad_faces.begin(), w.cad_faces.end());
  w.cad_faces.erase(std::unique(w.cad_faces.begin(), w.cad_faces.end()), w.cad_faces.end());
  return w;
}

std::string worst_element_line(const WorstElement& w) {
  std::ostringstream os;
  os << "worst element " << w.tet << " (S_J " << w.scaled_jacobian << ") at (" << w.centroid(0) << ", " << w.centroid(1)
     << ", " << w.centroid(2) << ")";
  const char* sep = "; ";
  for (const auto& [edge, angle] : w.cad_edges) {
    os << sep << "CAD edge " << edge << " (face normals " << angle << " deg)";
    sep = ", ";
  }
  for (const auto& [vertex, angle] : w.cad_vertices) {
    os << sep << "CAD vertex " << vertex << " (corner " << angle << " deg)";
    sep = ", ";
  }
  return os.str();
}

}  // namespace curvemesh
