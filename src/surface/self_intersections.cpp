// self_intersecting_triangles: CGAL's self-intersection test on each solid's closed shell.
// CGAL before OpenCASCADE (OCCT's Handle() macro breaks CGAL::Handle).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cstdlib>
#include <iterator>
#include <unordered_map>
#include <utility>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/surface/surface.h"
#include "surface/surface_internal.h"

namespace curvemesh {

std::vector<int> self_intersecting_triangles(const SurfaceMesh& mesh, const CadModel& model) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Shell = CGAL::Surface_mesh<Kernel::Point_3>;
  CURVEMESH_VERIFY(model.occt, Stage::surface, ExitCode::meshing, "the CAD model is empty");
  std::vector<int> bad;
  for (const std::vector<int>& triangles : surface_detail::solid_shells(mesh, *model.occt)) {
    if (triangles.empty()) continue;
    Shell shell;
    std::unordered_map<int, Shell::Vertex_index> vertex;
    std::vector<int> triangle_of;  // shell face index -> mesh triangle
    for (int entry : triangles) {
      const int t = std::abs(entry) - 1;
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
