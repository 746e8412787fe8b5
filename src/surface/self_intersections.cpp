// self_intersecting_triangles: CGAL's self-intersection test on each solid's closed shell.
// CGAL before OpenCASCADE (OCCT's Handle() macro breaks CGAL::Handle).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <iterator>
#include <unordered_map>
#include <utility>
#include <vector>

#include "curvemesh/surface/surface.h"

namespace curvemesh {

std::vector<int> self_intersecting_triangles(const SurfaceMesh& mesh, const CadModel& model) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Shell = CGAL::Surface_mesh<Kernel::Point_3>;
  // Per solid: its triangles, flipped (stored as -1 - t) where the face bounds it as its second solid.
  std::vector<std::vector<int>> solid_triangles(model.info.solids + 1);
  std::vector<std::vector<int>> solids_of_face(model.info.faces + 1);
  for (int f = 1; f <= model.info.faces; ++f) solids_of_face[f] = face_solids(model, f);
  for (Eigen::Index t = 0; t < mesh.triangles.rows(); ++t) {
    const std::vector<int>& solids = solids_of_face[mesh.triangle_face(t)];
    for (size_t k = 0; k < solids.size(); ++k)
      if (solids[k] >= 1 && solids[k] <= model.info.solids)
        solid_triangles[solids[k]].push_back(k == 0 ? static_cast<int>(t) : -1 - static_cast<int>(t));
  }
  std::vector<int> bad;
  for (const std::vector<int>& triangles : solid_triangles) {
    if (triangles.empty()) continue;
    Shell shell;
    std::unordered_map<int, Shell::Vertex_index> vertex;
    std::vector<int> triangle_of;  // shell face index -> mesh triangle
    for (int entry : triangles) {
      const int t = entry >= 0 ? entry : -1 - entry;
      Shell::Vertex_index v[3];
      for (int k = 0; k < 3; ++k) {
        const int id = mesh.triangles(t, k);
        auto it = vertex.find(id);
        if (it == vertex.end())
          it = vertex.emplace(id, shell.add_vertex({mesh.vertices(id, 0), mesh.vertices(id, 1), mesh.vertices(id, 2)})).first;
        v[k] = it->second;
      }
      if (entry < 0) std::swap(v[1], v[2]);
      if (shell.add_face(v[0], v[1], v[2]) == Shell::null_face()) continue;  // not manifold: left out
      triangle_of.push_back(t);
    }
    std::vector<std::pair<Shell::Face_index, Shell::Face_index>> pairs;
    CGAL::Polygon_mesh_processing::self_intersections(shell, std::back_inserter(pairs));
    for (const auto& [a, b] : pairs) {
      bad.push_back(triangle_of[static_cast<size_t>(a)]);
      bad.push_back(triangle_of[static_cast<size_t>(b)]);
    }
  }
  std::sort(bad.begin(), bad.end());
  bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
  return bad;
}

}  // namespace curvemesh
