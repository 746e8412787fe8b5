// Test support for the io tests: small hand-built meshes and a runner for Debian's python3
// (the one python3-gmsh / python3-meshio are installed for).
#pragma once

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <Eigen/Geometry>

#include "curvemesh/core/mesh.h"

namespace curvemesh::io::testing {

/// An n x n x n grid of unit-cube cells over [0,1]^3, each cell split into 6 Kuhn tets
/// (conforming), positively oriented. Region 1 = cells with x < 1/2, region 2 = the rest
/// (n even). CAD faces: x=0 -> 1, x=1 -> 2, y=0 -> 3, y=1 -> 4, z=0 -> 5, z=1 -> 6, the
/// interface x = 1/2 -> 7. Boundary triangles point out of the region with the smaller id.
inline TetMesh cube_tet_mesh(int n = 2) {
  TetMesh m;
  const int nv = n + 1;
  auto vid = [&](int i, int j, int k) { return i + nv * (j + nv * k); };
  m.vertices.resize(nv * nv * nv, 3);
  for (int k = 0; k < nv; ++k)
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nv; ++i)
        m.vertices.row(vid(i, j, k)) << double(i) / n, double(j) / n, double(k) / n;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  std::vector<std::array<int, 4>> tets;
  std::vector<int> region;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& p : perms) {
          int c[3] = {i, j, k};
          std::array<int, 4> t;
          t[0] = vid(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            t[s + 1] = vid(c[0], c[1], c[2]);
          }
          const Eigen::RowVector3d a = m.vertices.row(t[1]) - m.vertices.row(t[0]);
          const Eigen::RowVector3d b = m.vertices.row(t[2]) - m.vertices.row(t[0]);
          const Eigen::RowVector3d d = m.vertices.row(t[3]) - m.vertices.row(t[0]);
          if (a.cross(b).dot(d) < 0) std::swap(t[1], t[2]);
          tets.push_back(t);
          region.push_back(2 * i < n ? 1 : 2);
        }
  m.tets.resize(static_cast<int>(tets.size()), 4);
  m.tet_region.resize(static_cast<int>(tets.size()));
  for (size_t t = 0; t < tets.size(); ++t) {
    for (int c = 0; c < 4; ++c) m.tets(static_cast<int>(t), c) = tets[t][c];
    m.tet_region(static_cast<int>(t)) = region[t];
  }
  // Faces (opposite corner c): outward orientation for a positive tet.
  const int face[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  std::map<std::array<int, 3>, std::vector<std::pair<int, int>>> faces;  // sorted -> (tet, f)
  for (size_t t = 0; t < tets.size(); ++t)
    for (int f = 0; f < 4; ++f) {
      std::array<int, 3> key = {tets[t][face[f][0]], tets[t][face[f][1]], tets[t][face[f][2]]};
      std::sort(key.begin(), key.end());
      faces[key].push_back({static_cast<int>(t), f});
    }
  std::vector<std::array<int, 3>> tris;
  std::vector<int> tri_face;
  for (const auto& [key, users] : faces) {
    int cad = 0, owner = users[0].first, f = users[0].second;
    if (users.size() == 2) {
      if (region[users[0].first] == region[users[1].first]) continue;
      cad = 7;
      if (region[users[1].first] < region[users[0].first]) {
        owner = users[1].first;
        f = users[1].second;
      }
    } else {
      Eigen::RowVector3d c = (m.vertices.row(key[0]) + m.vertices.row(key[1]) + m.vertices.row(key[2])) / 3;
      for (int axis = 0; axis < 3; ++axis) {
        if (std::abs(c(axis)) < 1e-12) cad = 2 * axis + 1;
        if (std::abs(c(axis) - 1) < 1e-12) cad = 2 * axis + 2;
      }
    }
    tris.push_back({tets[owner][face[f][0]], tets[owner][face[f][1]], tets[owner][face[f][2]]});
    tri_face.push_back(cad);
  }
  m.boundary_triangles.resize(static_cast<int>(tris.size()), 3);
  m.boundary_face.resize(static_cast<int>(tris.size()));
  for (size_t f = 0; f < tris.size(); ++f) {
    for (int c = 0; c < 3; ++c) m.boundary_triangles(static_cast<int>(f), c) = tris[f][c];
    m.boundary_face(static_cast<int>(f)) = tri_face[f];
  }
  m.vertex_on.dim = Tags::Constant(m.vertices.rows(), 3);
  m.vertex_on.entity = Tags::Constant(m.vertices.rows(), 1);
  m.vertex_on.param = Params::Zero(m.vertices.rows(), 2);
  return m;
}

/// The P2 version of cube_tet_mesh: mid-edge nodes after the corners, moved off the straight
/// edge by a small smooth displacement (`bend` times the edge length), so elements are curved
/// but valid. Node classification: dim 3 / region 1 for all (tests do not rely on it).
inline QuadraticTetMesh cube_quadratic_mesh(int n = 2, double bend = 0.03) {
  const TetMesh lin = cube_tet_mesh(n);
  QuadraticTetMesh q;
  std::map<std::pair<int, int>, int> edge_node;
  std::vector<Eigen::RowVector3d> nodes;
  for (int v = 0; v < lin.vertices.rows(); ++v) nodes.push_back(lin.vertices.row(v));
  auto mid = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    const auto it = edge_node.find(key);
    if (it != edge_node.end()) return it->second;
    const Eigen::RowVector3d pa = nodes[key.first], pb = nodes[key.second];
    Eigen::RowVector3d p = 0.5 * (pa + pb);
    const double len = (pb - pa).norm();
    p += bend * len * Eigen::RowVector3d(std::sin(7 * p(1) + 1), std::cos(5 * p(2)), std::sin(3 * p(0) + 2 * p(1)));
    nodes.push_back(p);
    return edge_node[key] = static_cast<int>(nodes.size()) - 1;
  };
  q.tets.resize(lin.tets.rows(), 10);
  for (int t = 0; t < lin.tets.rows(); ++t) {
    for (int c = 0; c < 4; ++c) q.tets(t, c) = lin.tets(t, c);
    for (int e = 0; e < 6; ++e) q.tets(t, 4 + e) = mid(lin.tets(t, kTetEdge[e][0]), lin.tets(t, kTetEdge[e][1]));
  }
  q.boundary_triangles.resize(lin.boundary_triangles.rows(), 6);
  for (int f = 0; f < lin.boundary_triangles.rows(); ++f) {
    for (int c = 0; c < 3; ++c) q.boundary_triangles(f, c) = lin.boundary_triangles(f, c);
    for (int e = 0; e < 3; ++e)
      q.boundary_triangles(f, 3 + e) = mid(lin.boundary_triangles(f, kTriEdge[e][0]), lin.boundary_triangles(f, kTriEdge[e][1]));
  }
  q.nodes.resize(static_cast<int>(nodes.size()), 3);
  for (size_t v = 0; v < nodes.size(); ++v) q.nodes.row(static_cast<int>(v)) = nodes[v];
  q.tet_region = lin.tet_region;
  q.boundary_face = lin.boundary_face;
  q.node_dim = Tags::Constant(q.nodes.rows(), 3);
  q.node_entity = Tags::Constant(q.nodes.rows(), 1);
  return q;
}

/// `mesh` turned a quarter turn about z and a half turn about x: its zero coordinates become
/// +-1e-17-ish numbers whose shortest text (1.2246467991473532e-16) has 22 characters, as the
/// corpus's rotated parts have.
inline QuadraticTetMesh quarter_turned(QuadraticTetMesh mesh) {
  const Eigen::Matrix3d turn = (Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  mesh.nodes = (mesh.nodes * turn.transpose()).eval();
  return mesh;
}

/// A fresh empty directory for one test.
inline std::string temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("curvemesh_io_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

struct PythonResult {
  int status = -1;
  std::string output;  // stdout
};

/// Runs `script` with Debian's /usr/bin/python3 (args appended to sys.argv); stdout captured.
inline PythonResult run_python(const std::string& script, const std::vector<std::string>& args = {}) {
  static int counter = 0;
  const std::string path = std::filesystem::temp_directory_path() /
                           ("curvemesh_io_py_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".py");
  { std::ofstream(path) << script; }
  std::string cmd = "/usr/bin/python3 " + path;
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " 2>/dev/null";
  PythonResult r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  r.status = ::pclose(pipe);
  std::filesystem::remove(path);
  return r;
}

/// Whether Debian's python3 can import `module` (cached per module).
inline bool python_has(const std::string& module) {
  static std::map<std::string, bool> known;
  const auto it = known.find(module);
  if (it != known.end()) return it->second;
  return known[module] = run_python("import " + module + "\nprint('ok')\n").output == "ok\n";
}

/// The numbers of a text, in order (up to the first word that is not one).
inline std::vector<double> numbers_in(const std::string& text) {
  std::istringstream in(text);
  std::vector<double> values;
  for (double x; in >> x;) values.push_back(x);
  return values;
}

/// Node coordinates as Gmsh's own reader reads `mesh`: x y z of every node, by node tag.
inline std::vector<double> gmsh_node_coordinates(const std::string& mesh) {
  const char* script = R"(
import sys, gmsh
gmsh.initialize(["-v", "0"])
gmsh.option.setNumber("General.Terminal", 0)
gmsh.open(sys.argv[1])
tags, coords, _ = gmsh.model.mesh.getNodes()
for t, i in sorted((int(t), i) for i, t in enumerate(tags)):
    print("%.17g %.17g %.17g" % tuple(coords[3 * i:3 * i + 3]))
gmsh.finalize()
)";
  return numbers_in(run_python(script, {mesh}).output);
}

}  // namespace curvemesh::io::testing
