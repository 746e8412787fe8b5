// core_surface and join_layer_and_core (boundary_layer.h): the core's boundary, and one mesh of the
// layer's tets and the core's.
#include <algorithm>
#include <array>
#include <map>
#include <set>

#include "curvemesh/core/error.h"
#include "curvemesh/volume/boundary_layer.h"

namespace curvemesh {
namespace {

// Node of column `c`'s top (its base vertex for a vertex without a column).
int top_node(const SurfaceMesh& s, const BoundaryLayer& l, int v) {
  const int c = l.column_of_vertex[v];
  return c < 0 ? v : static_cast<int>(s.vertices.rows()) + c * l.layers + l.layers - 1;
}

std::array<int, 3> sorted(int a, int b, int c) {
  std::array<int, 3> t = {a, b, c};
  std::sort(t.begin(), t.end());
  return t;
}

bool layered_edge(const std::set<std::pair<int, int>>& edges, int a, int b) {
  return edges.count({std::min(a, b), std::max(a, b)}) > 0;
}

}  // namespace

SurfaceMesh core_surface(const SurfaceMesh& s, const BoundaryLayer& l, std::vector<int>* core_to_layer) {
  std::vector<int> index(static_cast<size_t>(l.nodes.rows()), -1);
  core_to_layer->clear();
  SurfaceMesh core;
  core.triangles.resize(s.triangles.rows(), 3);
  core.triangle_face = s.triangle_face;
  for (Eigen::Index f = 0; f < s.triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int node = top_node(s, l, s.triangles(f, k));
      if (index[node] < 0) index[node] = static_cast<int>(core_to_layer->size()), core_to_layer->push_back(node);
      core.triangles(f, k) = index[node];
    }
  const auto n = static_cast<Eigen::Index>(core_to_layer->size());
  core.vertices.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) core.vertices.row(i) = l.nodes.row((*core_to_layer)[i]);
  core.vertex_on.dim = Tags::Constant(n, 3);
  core.vertex_on.entity = Tags::Zero(n);
  core.vertex_on.param = Params::Zero(n, 2);
  return core;
}

TetMesh join_layer_and_core(const SurfaceMesh& s, const BoundaryLayer& l, const TetMesh& core,
                            const std::vector<int>& core_to_layer, Tags* tet_layer) {
  const auto layer_nodes = l.nodes.rows(), core_surface_nodes = static_cast<Eigen::Index>(core_to_layer.size());
  const Eigen::Index interior = core.vertices.rows() - core_surface_nodes;
  auto global = [&](int v) { return v < core_surface_nodes ? core_to_layer[v] : static_cast<int>(layer_nodes + v - core_surface_nodes); };
  TetMesh m;
  m.vertices.resize(layer_nodes + interior, 3);
  m.vertices.topRows(layer_nodes) = l.nodes;
  m.vertices.bottomRows(interior) = core.vertices.bottomRows(interior);
  m.tets.resize(l.tets.rows() + core.tets.rows(), 4);
  m.tets.topRows(l.tets.rows()) = l.tets;
  m.tet_region.resize(m.tets.rows());
  m.tet_region.head(l.tets.rows()) = l.tet_region;
  m.tet_region.tail(core.tets.rows()) = core.tet_region;
  for (Eigen::Index t = 0; t < core.tets.rows(); ++t)
    for (int k = 0; k < 4; ++k) m.tets(l.tets.rows() + t, k) = global(core.tets(t, k));
  if (tet_layer) {
    *tet_layer = Tags::Zero(m.tets.rows());
    tet_layer->head(l.tets.rows()) = l.tet_layer;
  }

  // Every boundary face must be a layered triangle, a moved triangle of a face without layers, or a
  // side triangle: the CAD face of each.
  std::set<std::pair<int, int>> layered_edges;
  std::map<std::array<int, 3>, int> face_of;
  for (Eigen::Index f = 0; f < s.triangles.rows(); ++f) {
    const int a = s.triangles(f, 0), b = s.triangles(f, 1), c = s.triangles(f, 2);
    if (l.column_of_vertex[a] >= 0 && l.column_of_vertex[b] >= 0 && l.column_of_vertex[c] >= 0 &&
        std::binary_search(l.tet_base_triangle.data(), l.tet_base_triangle.data() + l.tet_base_triangle.size(), f)) {
      face_of[sorted(a, b, c)] = s.triangle_face(f);
      for (int k = 0; k < 3; ++k) layered_edges.insert({std::min(s.triangles(f, k), s.triangles(f, (k + 1) % 3)),
                                                        std::max(s.triangles(f, k), s.triangles(f, (k + 1) % 3))});
    } else {
      face_of[sorted(top_node(s, l, a), top_node(s, l, b), top_node(s, l, c))] = s.triangle_face(f);
    }
  }
  for (Eigen::Index f = 0; f < l.side_triangles.rows(); ++f)
    face_of[sorted(l.side_triangles(f, 0), l.side_triangles(f, 1), l.side_triangles(f, 2))] = l.side_face(f);
  m.boundary_triangles = boundary_faces(m.tets, m.tet_region);
  m.boundary_face.resize(m.boundary_triangles.rows());
  for (Eigen::Index f = 0; f < m.boundary_triangles.rows(); ++f) {
    const auto it = face_of.find(sorted(m.boundary_triangles(f, 0), m.boundary_triangles(f, 1), m.boundary_triangles(f, 2)));
    CURVEMESH_VERIFY(it != face_of.end(), Stage::volume, ExitCode::meshing,
                     "boundary layer: the layer and the core do not conform: boundary face ("
                         << m.boundary_triangles.row(f) << ") at " << m.vertices.row(m.boundary_triangles(f, 0))
                         << " is neither on the surface nor a side of the layer");
    m.boundary_face(f) = it->second;
  }

  // Curve segments: on a layered triangle they stay at the base; elsewhere they move to the tops.
  const Eigen::Index segments = s.curve_segments.rows();
  m.curve_segments.resize(segments + l.column_segments.rows(), 2);
  m.segment_curve.resize(m.curve_segments.rows());
  for (Eigen::Index k = 0; k < segments; ++k) {
    const int a = s.curve_segments(k, 0), b = s.curve_segments(k, 1);
    const bool stays = layered_edge(layered_edges, a, b);
    m.curve_segments(k, 0) = stays ? a : top_node(s, l, a);
    m.curve_segments(k, 1) = stays ? b : top_node(s, l, b);
  }
  m.segment_curve.head(segments) = s.segment_curve;
  m.curve_segments.bottomRows(l.column_segments.rows()) = l.column_segments;
  m.segment_curve.tail(l.column_segments.rows()) = l.column_curve;

  const Eigen::Index n = m.vertices.rows(), vs = s.vertices.rows();
  m.vertex_on.dim.resize(n), m.vertex_on.entity.resize(n);
  m.vertex_on.param = Params::Zero(n, 2);
  m.vertex_on.dim.head(vs) = s.vertex_on.dim;
  m.vertex_on.entity.head(vs) = s.vertex_on.entity;
  m.vertex_on.param.topRows(vs) = s.vertex_on.param;
  for (Eigen::Index v = vs; v < layer_nodes; ++v) {
    const auto c = (v - vs) / l.layers;
    m.vertex_on.dim(v) = l.column_dim(c), m.vertex_on.entity(v) = l.column_entity(c);
  }
  for (Eigen::Index v = 0; v < interior; ++v) {
    m.vertex_on.dim(layer_nodes + v) = 3;
    m.vertex_on.entity(layer_nodes + v) = core.vertex_on.entity(core_surface_nodes + v);
  }
  return m;
}

}  // namespace curvemesh
