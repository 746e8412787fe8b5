// Abaqus / CalculiX .inp writer, see curvemesh/io/formats.h.
#include <algorithm>
#include <map>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/io/formats.h"
#include "curvemesh/io/node_ordering.h"
#include "mesh_topology.h"
#include "real_format.h"
#include "text_writer.h"

namespace curvemesh::io {
namespace {

/// CalculiX reads at most 20 characters of a number (and Abaqus's fixed format 20 too).
constexpr int kFieldChars = 20;

void coordinate(detail::TextWriter& w, double x) {
  w << ", " << detail::format_real(x, kFieldChars).view();
}

/// Writes ids 16 per line (Abaqus data lines hold at most 16 entries).
void id_lines(detail::TextWriter& w, const std::vector<int>& ids) {
  for (std::size_t i = 0; i < ids.size(); ++i) {
    w << ids[i];
    w << ((i % 16 == 15 || i + 1 == ids.size()) ? "\n" : ", ");
  }
}

}  // namespace

void write_abaqus(const std::string& path, const VolumeMeshData& d) {
  validate(d);
  CURVEMESH_VERIFY(d.order <= 2, Stage::io, ExitCode::usage,
                   "cannot write " << path << ": Abaqus/CalculiX .inp has no tetrahedron of order " << d.order
                                   << " (C3D10 is its highest); write .msh, .vtu or .mesh");
  std::vector<int> owner_tet, owner_face;
  detail::boundary_owners(d, owner_tet, owner_face);
  for (std::size_t f = 0; f < owner_tet.size(); ++f)
    CURVEMESH_VERIFY(owner_tet[f] >= 0, Stage::io, ExitCode::input,
                     "cannot write " << path << ": boundary triangle " << f << " (CAD face "
                                     << d.triangle_face(static_cast<Eigen::Index>(f))
                                     << ") is not a face of any tetrahedron");
  // face id -> label k -> owner element ids; face id -> node ids.
  std::map<int, std::vector<int>[4]> surface;
  std::map<int, std::vector<int>> face_nodes;
  for (std::size_t f = 0; f < owner_tet.size(); ++f) {
    const int face = d.triangle_face(static_cast<Eigen::Index>(f));
    surface[face][owner_face[f]].push_back(owner_tet[f] + 1);
    auto& nodes = face_nodes[face];
    for (Eigen::Index k = 0; k < d.triangles.cols(); ++k)
      nodes.push_back(d.triangles(static_cast<Eigen::Index>(f), k) + 1);
  }
  std::map<int, std::vector<int>> region_tets;
  for (Eigen::Index t = 0; t < d.tets.rows(); ++t) region_tets[d.tet_region(t)].push_back(static_cast<int>(t));

  write_file_atomically(path, [&](AtomicFile& file) {
    detail::TextWriter w(file);
    w << "*HEADING\ncurvemesh: " << d.nodes.rows() << " nodes, " << d.tets.rows()
      << (d.order == 2 ? " C3D10" : " C3D4") << " elements, " << face_nodes.size() << " CAD faces\n";
    w << "*NODE, NSET=NALL\n";
    for (Eigen::Index v = 0; v < d.nodes.rows(); ++v)
    {
      w << v + 1;
      for (int k = 0; k < 3; ++k) coordinate(w, d.nodes(v, k));
      w << '\n';
    }
    const char* type = d.order == 2 ? "C3D10" : "C3D4";
    for (const auto& [region, tets] : region_tets) {
      w << "*ELEMENT, TYPE=" << type << ", ELSET=" << group_name(d, false, region, true) << '\n';
      int row[10];
      for (int t : tets) {
        if (d.order == 2) {
          to_format(kAbaqusTet10, &d.tets(t, 0), row);
        } else {
          for (int k = 0; k < 4; ++k) row[k] = d.tets(t, k);
        }
        w << t + 1;
        for (int k = 0; k < d.nodes_per_tet(); ++k) w << ", " << row[k] + 1;
        w << '\n';
      }
    }
    for (auto& [face, nodes] : face_nodes) {
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
      w << "*NSET, NSET=" << group_name(d, true, face, true) << '\n';
      id_lines(w, nodes);
    }
    for (auto& [face, labels] : surface) {
      const std::string name = group_name(d, true, face, true);
      for (int k = 0; k < 4; ++k) {
        if (labels[k].empty()) continue;
        std::sort(labels[k].begin(), labels[k].end());
        w << "*ELSET, ELSET=" << name << "_S" << k + 1 << '\n';
        id_lines(w, labels[k]);
      }
      w << "*SURFACE, NAME=" << name << ", TYPE=ELEMENT\n";
      for (int k = 0; k < 4; ++k)
        if (!labels[k].empty()) w << name << "_S" << k + 1 << ", S" << k + 1 << '\n';
    }
  });
}

}  // namespace curvemesh::io
