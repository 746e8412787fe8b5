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

// CAD entities (dim, tag) of the node blocks and element blocks, each with its box.
struct Entity {
  std::vector<int> nodes, elements;
  std::array<double, 3> lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::max()};
  std::array<double, 3> hi{std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest(),
                           std::numeric_limits<double>::lowest()};
  void add(const Points& p, int v) {
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p(v, k)), hi[k] = std::max(hi[k], p(v, k));
  }
};
using Entities = std::map<std::pair<int, int>, Entity>;  // (dim, tag), dims 0..2

Entities entities(const QuadraticTriMesh& m) {
  Entities e;
  for (Eigen::Index v = 0; v < m.nodes.rows(); ++v) {
    const int dim = std::clamp(m.node_dim(v), 0, 2);
    Entity& g = e[{dim, m.node_entity(v)}];
    g.nodes.push_back(static_cast<int>(v));
    g.add(m.nodes, static_cast<int>(v));
  }
  for (Eigen::Index s = 0; s < m.lines.rows(); ++s) {
    Entity& g = e[{1, m.line_curve(s)}];
    g.elements.push_back(static_cast<int>(s));
    for (int k = 0; k < 3; ++k) g.add(m.nodes, m.lines(s, k));
  }
  for (Eigen::Index f = 0; f < m.triangles.rows(); ++f) {
    Entity& g = e[{2, written_group(m, f)}];
    g.elements.push_back(static_cast<int>(f));
    for (int k = 0; k < 6; ++k) g.add(m.nodes, m.triangles(f, k));
  }
  return e;
}

std::string group(const QuadraticTriMesh& m, int dim, int tag) {
  if (dim == 2 && m.layer_group > 0 && tag == m.layer_group) return "boundary_layer";
  return (dim == 1 ? "edge_" : "face_") + std::to_string(tag);
}

std::set<int> written_groups(const QuadraticTriMesh& m) {
  std::set<int> g;
  for (Eigen::Index f = 0; f < m.triangles.rows(); ++f) g.insert(written_group(m, f));
  return g;
}

// $MeshFormat (ASCII) and $PhysicalNames: edge_<id> (dim 1) and face_<id> (dim 2), one per CAD entity.
void header_and_groups(TextWriter& w, const QuadraticTriMesh& m, const char* version) {
  w << "$MeshFormat\n" << version << " 0 8\n$EndMeshFormat\n";
  const std::set<int> curves(m.line_curve.data(), m.line_curve.data() + m.line_curve.size());
  const std::set<int> faces = written_groups(m);
  w << "$PhysicalNames\n" << curves.size() + faces.size() << '\n';
  for (int c : curves) w << "1 " << c << " \"" << group(m, 1, c) << "\"\n";
  for (int f : faces) w << "2 " << f << " \"" << group(m, 2, f) << "\"\n";
  w << "$EndPhysicalNames\n";
}

void write41(TextWriter& w, const QuadraticTriMesh& m) {
  const Entities e = entities(m);
  header_and_groups(w, m, "4.1");
  w << "$Entities\n";
  std::array<int, 3> count{0, 0, 0};
  for (const auto& [key, g] : e) ++count[key.first];
  w << count[0] << ' ' << count[1] << ' ' << count[2] << " 0\n";
  for (const auto& [key, g] : e) {
    const auto [dim, tag] = key;
    w << tag;
    if (dim == 0) {
      for (int k = 0; k < 3; ++k) w << ' ' << g.lo[k];
      w << " 0\n";
      continue;
    }
    for (int k = 0; k < 3; ++k) w << ' ' << g.lo[k];
    for (int k = 0; k < 3; ++k) w << ' ' << g.hi[k];
    const bool physical = !g.elements.empty();
    w << (physical ? " 1 " : " 0") << (physical ? std::to_string(tag) : "") << " 0\n";
  }
  const Eigen::Index n = m.nodes.rows();
  size_t node_blocks = 0;
  for (const auto& [key, g] : e) node_blocks += !g.nodes.empty();
  w << "$EndEntities\n$Nodes\n" << node_blocks << ' ' << n << ' ' << (n ? 1 : 0) << ' ' << n << '\n';
  for (const auto& [key, g] : e) {
    if (g.nodes.empty()) continue;
    w << key.first << ' ' << key.second << " 0 " << g.nodes.size() << '\n';
    for (int v : g.nodes) w << v + 1 << '\n';
    for (int v : g.nodes) w << m.nodes(v, 0) << ' ' << m.nodes(v, 1) << ' ' << m.nodes(v, 2) << '\n';
  }
  const Eigen::Index ns = m.lines.rows(), nf = m.triangles.rows();
  int blocks = 0;
  for (const auto& [key, g] : e) blocks += key.first > 0 && !g.elements.empty();
  w << "$EndNodes\n$Elements\n" << blocks << ' ' << ns + nf << ' ' << (ns + nf ? 1 : 0) << ' ' << ns + nf << '\n';
  for (const auto& [key, g] : e) {
    if (key.first == 0 || g.elements.empty()) continue;
    const bool line = key.first == 1;
    w << key.first << ' ' << key.second << ' ' << (line ? 8 : 9) << ' ' << g.elements.size() << '\n';
    for (int r : g.elements) {
      w << (line ? r + 1 : ns + r + 1);
      if (line) {
        int row[3];
        to_format(kGmshLine3, &m.lines(r, 0), row);
        for (int k = 0; k < 3; ++k) w << ' ' << row[k] + 1;
      } else {
        int row[6];
        to_format(kGmshTri6, &m.triangles(r, 0), row);
        for (int k = 0; k < 6; ++k) w << ' ' << row[k] + 1;
      }
      w << '\n';
    }
  }
  w << "$EndElements\n";
}

void write22(TextWriter& w, const QuadraticTriMesh& m) {
  header_and_groups(w, m, "2.2");
  w << "$Nodes\n" << m.nodes.rows() << '\n';
  for (Eigen::Index v = 0; v < m.nodes.rows(); ++v)
    w << v + 1 << ' ' << m.nodes(v, 0) << ' ' << m.nodes(v, 1) << ' ' << m.nodes(v, 2) << '\n';
  const Eigen::Index ns = m.lines.rows(), nf = m.triangles.rows();
  w << "$EndNodes\n$Elements\n" << ns + nf << '\n';
  for (Eigen::Index s = 0; s < ns; ++s) {
    int row[3];
    to_format(kGmshLine3, &m.lines(s, 0), row);
    w << s + 1 << " 8 2 " << m.line_curve(s) << ' ' << m.line_curve(s);
    for (int k = 0; k < 3; ++k) w << ' ' << row[k] + 1;
    w << '\n';
  }
  for (Eigen::Index f = 0; f < nf; ++f) {
    int row[6];
    to_format(kGmshTri6, &m.triangles(f, 0), row);
    w << ns + f + 1 << " 9 2 " << written_group(m, f) << ' ' << written_group(m, f);
    for (int k = 0; k < 6; ++k) w << ' ' << row[k] + 1;
    w << '\n';
  }
  w << "$EndElements\n";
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

// The triangles as a VolumeMeshData without tets, for the writers of tet meshes that also take
// triangles (.vtu, .mesh, .unv).
VolumeMeshData as_volume_data(const QuadraticTriMesh& m) {
  VolumeMeshData d;
  d.order = 2;
  d.nodes = m.nodes;
  d.tets = IndexMatrix(0, 10);
  d.tet_region = Tags(0);
  d.triangles = m.triangles;
  d.triangle_face = m.triangle_face;
  for (Eigen::Index f = 0; f < m.triangles.rows(); ++f) d.triangle_face(f) = written_group(m, f);
  return d;
}

// `mesh` already scaled.
void write_scaled(const std::string& path, const QuadraticTriMesh& mesh, const TriWriteOptions& options) {
  check(mesh);
  const std::string ext = lower_extension(path);
  if (ext == ".vtu") return write_vtu(path, as_volume_data(mesh));
  if (ext == ".mesh") return write_medit(path, as_volume_data(mesh));
  if (ext == ".unv") return write_unv(path, as_volume_data(mesh));
  CURVEMESH_VERIFY(ext == ".msh" || ext == ".inp", Stage::io, ExitCode::usage,
                   "unknown output format '" << (ext.empty() ? std::string("(no extension)") : ext) << "' for " << path
                                             << "; supported: .msh .vtu .inp .unv .mesh");
  if (ext == ".inp" && mesh.planar) check_in_z_plane(path, mesh);  // before any file is opened
  write_file_atomically(path, [&](AtomicFile& file) {
    TextWriter w(file);
    if (ext == ".inp") return write_inp(w, mesh, options.plane_stress);
    if (options.msh_version == MshVersion::v41) return write41(w, mesh);
    write22(w, mesh);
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
