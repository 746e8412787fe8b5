#include "curvemesh/io/volume_mesh_data.h"

#include <cctype>

#include <algorithm>
#include <array>
#include <unordered_map>

#include "curvemesh/core/error.h"
#include "curvemesh/io/node_ordering.h"
#include "mesh_topology.h"

namespace curvemesh::io {

VolumeMeshData to_volume_mesh_data(const TetMesh& mesh) {
  VolumeMeshData d;
  d.order = 1;
  d.nodes = mesh.vertices;
  d.tets = mesh.tets;
  d.tet_region = mesh.tet_region;
  d.triangles = mesh.boundary_triangles;
  d.triangle_face = mesh.boundary_face;
  if (mesh.vertex_on.dim.size() == mesh.vertices.rows()) {
    d.node_dim = mesh.vertex_on.dim;
    d.node_entity = mesh.vertex_on.entity;
  }
  return d;
}

namespace {

template <typename Mesh>
VolumeMeshData curved_mesh_data(const Mesh& mesh, int order) {
  VolumeMeshData d;
  d.order = order;
  d.nodes = mesh.nodes;
  d.tets = mesh.tets;
  d.tet_region = mesh.tet_region;
  d.triangles = mesh.boundary_triangles;
  d.triangle_face = mesh.boundary_face;
  if (mesh.node_dim.size() == mesh.nodes.rows()) {
    d.node_dim = mesh.node_dim;
    d.node_entity = mesh.node_entity;
  }
  return d;
}

}  // namespace

VolumeMeshData to_volume_mesh_data(const QuadraticTetMesh& mesh) { return curved_mesh_data(mesh, 2); }
VolumeMeshData to_volume_mesh_data(const HighOrderTetMesh& mesh) { return curved_mesh_data(mesh, mesh.order); }

void validate(const VolumeMeshData& d) {
  auto fail = [](const std::string& what) {
    throw Error(Stage::io, ExitCode::input, "invalid mesh data: " + what);
  };
  if (d.order < 1 || d.order > kMaxWriteOrder) fail("order must be 1 to " + std::to_string(kMaxWriteOrder));
  if (d.tets.rows() > 0 && d.tets.cols() != d.nodes_per_tet()) fail("tets have wrong column count");
  if (d.triangles.rows() > 0 && d.triangles.cols() != d.nodes_per_triangle())
    fail("triangles have wrong column count");
  if (d.tet_region.size() != d.tets.rows()) fail("tet_region size differs from tet count");
  if (d.triangle_face.size() != d.triangles.rows()) fail("triangle_face size differs");
  const int n = static_cast<int>(d.nodes.rows());
  if (d.tets.size() > 0 && (d.tets.minCoeff() < 0 || d.tets.maxCoeff() >= n))
    fail("tet node index out of range");
  if (d.triangles.size() > 0 && (d.triangles.minCoeff() < 0 || d.triangles.maxCoeff() >= n))
    fail("triangle node index out of range");
  if (d.node_dim.size() != 0 && (d.node_dim.size() != n || d.node_entity.size() != n))
    fail("node classification size differs from node count");
  if (d.tet_partition.size() != 0 && (d.tet_partition.size() != d.tets.rows() || d.tet_partition.minCoeff() < 1))
    fail("tet_partition must hold one partition >= 1 per tet");
  if (d.lines.rows() > 0 && d.lines.cols() != d.order + 1) fail("lines have wrong column count");
  if (d.line_curve.size() != d.lines.rows()) fail("line_curve size differs from line count");
  if (d.lines.size() > 0 && (d.lines.minCoeff() < 0 || d.lines.maxCoeff() >= n)) fail("line node index out of range");
  if (d.lines.rows() > 0 && d.tet_partition.size() != 0) fail("a partitioned mesh has no line elements");
}

namespace {

void derive_or_copy_classification(const VolumeMeshData& d, Tags& dim, Tags& entity) {
  if (d.node_dim.size() == d.nodes.rows() && d.node_entity.size() == d.nodes.rows()) {
    dim = d.node_dim;
    entity = d.node_entity;
  } else {
    detail::classify_nodes_by_elements(d, dim, entity);
  }
}

}  // namespace

QuadraticTetMesh to_quadratic_tet_mesh(const VolumeMeshData& d) {
  CURVEMESH_VERIFY(d.order == 2, Stage::io, ExitCode::input,
                   "expected a quadratic (10-node) tet mesh, got order " << d.order);
  validate(d);
  QuadraticTetMesh m;
  m.nodes = d.nodes;
  m.tets = d.tets;
  m.tet_region = d.tet_region;
  m.boundary_triangles = d.triangles;
  m.boundary_face = d.triangle_face;
  derive_or_copy_classification(d, m.node_dim, m.node_entity);
  return m;
}

TetMesh to_tet_mesh(const VolumeMeshData& d) {
  CURVEMESH_VERIFY(d.order == 1, Stage::io, ExitCode::input,
                   "expected a linear (4-node) tet mesh, got order " << d.order);
  validate(d);
  TetMesh m;
  m.vertices = d.nodes;
  m.tets = d.tets;
  m.tet_region = d.tet_region;
  m.boundary_triangles = d.triangles;
  m.boundary_face = d.triangle_face;
  derive_or_copy_classification(d, m.vertex_on.dim, m.vertex_on.entity);
  m.vertex_on.param = Params::Zero(d.nodes.rows(), 2);
  return m;
}

namespace detail {

std::vector<int> distinct(const Tags& tags) {
  std::vector<int> v(tags.data(), tags.data() + tags.size());
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

void classify_nodes_by_elements(const VolumeMeshData& d, Tags& dim, Tags& entity) {
  classify_nodes_by_elements(d, d.triangle_face, d.tet_region, dim, entity);
}

void classify_nodes_by_elements(const VolumeMeshData& d, const Tags& triangle_entity, const Tags& tet_entity,
                                Tags& dim, Tags& entity) {
  const Eigen::Index n = d.nodes.rows();
  dim = Tags::Constant(n, -1);
  entity = Tags::Zero(n);
  for (Eigen::Index f = 0; f < d.triangles.rows(); ++f)
    for (Eigen::Index k = 0; k < d.triangles.cols(); ++k) {
      const int v = d.triangles(f, k);
      if (dim(v) < 0) {
        dim(v) = 2;
        entity(v) = triangle_entity(f);
      }
    }
  for (Eigen::Index t = 0; t < d.tets.rows(); ++t)
    for (Eigen::Index k = 0; k < d.tets.cols(); ++k) {
      const int v = d.tets(t, k);
      if (dim(v) < 0) {
        dim(v) = 3;
        entity(v) = tet_entity(t);
      }
    }
  const int fallback = tet_entity.size() > 0 ? tet_entity.minCoeff() : 1;
  for (Eigen::Index v = 0; v < n; ++v)
    if (dim(v) < 0) {
      dim(v) = 3;
      entity(v) = fallback;
    }
}

namespace {

struct TripleHash {
  std::size_t operator()(const std::array<int, 3>& a) const {
    std::uint64_t h = static_cast<std::uint32_t>(a[0]);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(a[1]);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(a[2]);
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

std::array<int, 3> sorted3(int a, int b, int c) {
  std::array<int, 3> s = {a, b, c};
  std::sort(s.begin(), s.end());
  return s;
}

}  // namespace

void boundary_owners(const VolumeMeshData& d, std::vector<int>& owner_tet,
                     std::vector<int>& owner_face) {
  const auto nf = static_cast<std::size_t>(d.triangles.rows());
  owner_tet.assign(nf, -1);
  owner_face.assign(nf, -1);
  std::unordered_map<std::array<int, 3>, int, TripleHash> index;
  index.reserve(nf * 2);
  for (std::size_t f = 0; f < nf; ++f)
    index.emplace(sorted3(d.triangles(f, 0), d.triangles(f, 1), d.triangles(f, 2)),
                  static_cast<int>(f));
  for (Eigen::Index t = 0; t < d.tets.rows(); ++t)
    for (int s = 0; s < 4; ++s) {
      const auto key = sorted3(d.tets(t, kAbaqusTetFace[s][0]), d.tets(t, kAbaqusTetFace[s][1]),
                               d.tets(t, kAbaqusTetFace[s][2]));
      const auto it = index.find(key);
      if (it == index.end()) continue;
      int& owner = owner_tet[static_cast<std::size_t>(it->second)];
      if (owner < 0 || d.tet_region(t) < d.tet_region(owner)) {
        owner = static_cast<int>(t);
        owner_face[static_cast<std::size_t>(it->second)] = s;
      }
    }
}

Tags triangle_partitions(const VolumeMeshData& d) {
  std::vector<int> owner_tet, owner_face;
  boundary_owners(d, owner_tet, owner_face);
  Tags partition = Tags::Ones(d.triangles.rows());
  for (Eigen::Index f = 0; f < partition.size(); ++f)
    if (owner_tet[static_cast<std::size_t>(f)] >= 0) partition(f) = d.tet_partition(owner_tet[static_cast<std::size_t>(f)]);
  return partition;
}

}  // namespace detail
std::string group_name(const VolumeMeshData& data, bool face, int tag, bool identifier) {
  const std::map<int, std::string>& names = face ? data.face_names : data.region_names;
  const auto it = names.find(tag);
  if (it == names.end() || it->second.empty()) return (face ? "face_" : "solid_") + std::to_string(tag);
  std::string name = it->second;
  if (!identifier) return name;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') c = '_';
  return std::isalpha(static_cast<unsigned char>(name[0])) ? name : "g_" + name;
}

}  // namespace curvemesh::io
