// Writers of curved P2 triangle meshes, see curvemesh/io/tri_mesh_write.h.
#include "curvemesh/io/tri_mesh_write.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/core/file_name.h"
#include "curvemesh/io/formats.h"
#include "curvemesh/io/node_ordering.h"
#include "real_format.h"
#include "text_writer.h"

namespace curvemesh::io {
namespace {

using detail::TextWriter;

void check(const QuadraticTriMesh& m) {
  const Eigen::Index n = m.nodes.rows();
  auto fail = [](const char* what) { throw Error(Stage::io, ExitCode::input, std::string("triangle mesh: ") + what); };
  if (m.triangle_face.size() != m.triangles.rows()) fail("triangle_face size differs from the triangle count");
  if (m.line_curve.size() != m.lines.rows()) fail("line_curve size differs from the line count");
  if (m.node_dim.size() != n || m.node_entity.size() != n) fail("node classification size differs from the node count");
  if (!m.nodes.allFinite()) fail("a node coordinate is not finite");
  if ((m.triangles.size() > 0 && (m.triangles.minCoeff() < 0 || m.triangles.maxCoeff() >= n)) ||
      (m.lines.size() > 0 && (m.lines.minCoeff() < 0 || m.lines.maxCoeff() >= n)))
    fail("a node index is out of range");
}

std::string group(const QuadraticTriMesh& m, int dim, int tag) {
  if (dim == 2 && m.layer_group > 0 && tag == m.layer_group) return "boundary_layer";
  return (dim == 1 ? "edge_" : "face_") + std::to_string(tag);
}

// Triangle f's nodes in the internal order, reversed (1 <-> 2, 3 <-> 5) when `flip`.
std::array<int, 6> oriented(const QuadraticTriMesh& m, Eigen::Index f, bool flip) {
  std::array<int, 6> t;
  for (int k = 0; k < 6; ++k) t[k] = m.triangles(f, k);
  if (flip) std::swap(t[1], t[2]), std::swap(t[3], t[5]);
  return t;
}

// Whether planar triangle f turns clockwise seen from +z.
bool clockwise(const QuadraticTriMesh& m, Eigen::Index f) {
  const Eigen::RowVector3d a = m.nodes.row(m.triangles(f, 0)), b = m.nodes.row(m.triangles(f, 1)),
                           c = m.nodes.row(m.triangles(f, 2));
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()) < 0;
}

void check_in_z_plane(const std::string& path, const QuadraticTriMesh& m) {
  if (m.nodes.rows() == 0) return;
  const double z0 = m.nodes.col(2).minCoeff(), z1 = m.nodes.col(2).maxCoeff();
  const double extent = (m.nodes.colwise().maxCoeff() - m.nodes.colwise().minCoeff()).norm();
  CURVEMESH_VERIFY(z1 - z0 <= 1e-12 * std::max(extent, 1e-300), Stage::io, ExitCode::usage,
                   "cannot write " << path << ": CalculiX's plane elements lie in a plane z = constant; this "
                                   << "domain spans z in [" << z0 << ", " << z1 << "]; write .msh, .vtu or .mesh");
}

void id_lines(TextWriter& w, const std::vector<int>& ids) {
  for (std::size_t i = 0; i < ids.size(); ++i) w << ids[i] << ((i % 16 == 15 || i + 1 == ids.size()) ? "\n" : ", ");
}

void write_inp(TextWriter& w, const QuadraticTriMesh& m, bool plane_stress) {
  const char* type = !m.planar ? "S6" : plane_stress ? "CPS6" : "CPE6";
  w << "*HEADING\ncurvemesh: " << m.nodes.rows() << " nodes, " << m.triangles.rows() << ' ' << type << " elements\n";
  w << "*NODE, NSET=NALL\n";
  for (Eigen::Index v = 0; v < m.nodes.rows(); ++v) {
    w << v + 1;
    for (int k = 0; k < 3; ++k) w << ", " << detail::format_real(m.nodes(v, k), 20).view();
    w << '\n';
  }
  std::map<int, std::vector<int>> by_face, face_nodes, curve_nodes;
  for (Eigen::Index f = 0; f < m.triangles.rows(); ++f) {
    by_face[written_group(m, f)].push_back(static_cast<int>(f));
    for (int k = 0; k < 6; ++k) face_nodes[m.triangle_face(f)].push_back(m.triangles(f, k) + 1);
  }
  for (Eigen::Index s = 0; s < m.lines.rows(); ++s)
    for (int k = 0; k < 3; ++k) curve_nodes[m.line_curve(s)].push_back(m.lines(s, k) + 1);
  for (const auto& [face, rows] : by_face) {
    w << "*ELEMENT, TYPE=" << type << ", ELSET=" << group(m, 2, face) << '\n';
    for (int f : rows) {
      const std::array<int, 6> t = oriented(m, f, m.planar && clockwise(m, f));
      int row[6];
      to_format(kAbaqusTri6, t.data(), row);
      w << f + 1;
      for (int k = 0; k < 6; ++k) w << ", " << row[k] + 1;
      w << '\n';
    }
  }
  for (auto* sets : {&face_nodes, &curve_nodes})
    for (auto& [tag, nodes] : *sets) {
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
      w << "*NSET, NSET=" << group(m, sets == &face_nodes ? 2 : 1, tag) << '\n';
      id_lines(w, nodes);
    }
}

// The triangles (in their written groups) and the lines as a VolumeMeshData without tets, for the
// writers of tet meshes that also take triangles (.msh, .vtu, .mesh, .unv).
VolumeMeshData as_volume_data(const QuadraticTriMesh& m) {
  VolumeMeshData d;
  d.order = 2;
  d.nodes = m.nodes;
  d.tets = IndexMatrix(0, 10);
  d.tet_region = Tags(0);
  d.triangles = m.triangles;
  d.triangle_face = m.triangle_face;
  for (Eigen::Index f = 0; f < m.triangles.rows(); ++f) d.triangle_face(f) = written_group(m, f);
  if (m.layer_group > 0) d.face_names[m.layer_group] = "boundary_layer";
  d.lines = m.lines;
  d.line_curve = m.line_curve;
  return d;
}

// `mesh` already scaled.
void write_scaled(const std::string& path, const QuadraticTriMesh& mesh, const TriWriteOptions& options) {
  check(mesh);
  const std::string ext = lower_extension(path);
  if (ext == ".vtu") return write_vtu(path, as_volume_data(mesh));
  if (ext == ".mesh") return write_medit(path, as_volume_data(mesh));
  if (ext == ".unv") return write_unv(path, as_volume_data(mesh));
  if (ext == ".msh") return write_msh(path, as_volume_data(mesh), {options.msh_version, options.binary});
  CURVEMESH_VERIFY(ext == ".inp", Stage::io, ExitCode::usage,
                   "unknown output format '" << (ext.empty() ? std::string("(no extension)") : ext) << "' for " << path
                                             << "; supported: .msh .vtu .inp .unv .mesh");
  if (ext == ".inp" && mesh.planar) check_in_z_plane(path, mesh);  // before any file is opened
  write_file_atomically(path, [&](AtomicFile& file) {
    TextWriter w(file);
    write_inp(w, mesh, options.plane_stress);
  });
}

}  // namespace

void write_tri_mesh(const std::string& path, const QuadraticTriMesh& mesh, const TriWriteOptions& options) {
  if (options.scale == 1) return write_scaled(path, mesh, options);
  QuadraticTriMesh scaled = mesh;
  scaled.nodes *= options.scale;
  write_scaled(path, scaled, options);
}

}  // namespace curvemesh::io
