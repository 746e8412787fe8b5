// VTK XML .vtu writer, see curvemesh/io/formats.h.
#include <cstdint>
#include <vector>

#include "curvemesh/io/formats.h"
#include "curvemesh/io/node_ordering.h"
#include "mesh_topology.h"
#include "text_writer.h"

namespace curvemesh::io {
namespace {

// Internal index -> VTK index of the tet cell written at `order` (VTK_TETRA, VTK_QUADRATIC_TETRA,
// then VTK_LAGRANGE_TETRAHEDRON).
std::vector<int> vtk_tet_map(int order) {
  if (order == 1) return {0, 1, 2, 3};
  if (order == 2) return std::vector<int>(kVtkTet10.begin(), kVtkTet10.end());
  return vtk_lagrange_tet_map(order);
}

static_assert(kVtkTri6[3] == 3 && kVtkTri6[4] == 4 && kVtkTri6[5] == 5, "the triangle loop keeps the internal order");

}  // namespace

void write_vtu(const std::string& path, const VolumeMeshData& d) {
  validate(d);
  const std::uint64_t nv = static_cast<std::uint64_t>(d.nodes.rows());
  const std::uint64_t nt = static_cast<std::uint64_t>(d.tets.rows());
  const std::uint64_t nf = static_cast<std::uint64_t>(d.triangles.rows());
  const std::uint64_t nc = nt + nf;
  const int pt = d.nodes_per_tet(), pf = d.nodes_per_triangle();
  const std::uint64_t nconn = nt * static_cast<std::uint64_t>(pt) + nf * static_cast<std::uint64_t>(pf);
  // Appended blocks: 8-byte length header + data, in this order (the last for a partitioned mesh).
  const bool partitioned = d.tet_partition.size() > 0;
  const int blocks = partitioned ? 7 : 6;
  const std::uint64_t sizes[] = {nv * 3 * 8, nconn * 8, nc * 8, nc, nc * 4, nc * 4, nc * 4};
  std::uint64_t offsets[7];
  std::uint64_t at = 0;
  for (int i = 0; i < blocks; ++i) {
    offsets[i] = at;
    at += 8 + sizes[i];
  }
  write_file_atomically(path, [&](AtomicFile& file) {
    detail::TextWriter w(file);
    auto array = [&](const char* type, const char* name, int comps, int i) {
      w << "<DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfComponents=\""
        << comps << "\" format=\"appended\" offset=\"" << offsets[i] << "\"/>\n";
    };
    w << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\""
      << nv << "\" NumberOfCells=\"" << nc << "\">\n<Points>\n";
    array("Float64", "Points", 3, 0);
    w << "</Points>\n<Cells>\n";
    array("Int64", "connectivity", 1, 1);
    array("Int64", "offsets", 1, 2);
    array("UInt8", "types", 1, 3);
    w << "</Cells>\n<CellData>\n";
    array("Int32", "region", 1, 4);
    array("Int32", "cad_face", 1, 5);
    if (partitioned) array("Int32", "partition", 1, 6);
    w << "</CellData>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_";
    w.binary<std::uint64_t>(sizes[0]);
    file.write(d.nodes.data(), static_cast<std::size_t>(sizes[0]));
    w.binary<std::uint64_t>(sizes[1]);
    const std::vector<int> tet_map = vtk_tet_map(d.order);
    std::vector<std::int64_t> row(static_cast<std::size_t>(pt));
    for (Eigen::Index t = 0; t < d.tets.rows(); ++t) {
      for (int k = 0; k < pt; ++k) row[static_cast<std::size_t>(tet_map[static_cast<std::size_t>(k)])] = d.tets(t, k);
      file.write(row.data(), sizeof(std::int64_t) * static_cast<std::size_t>(pt));
    }
    for (Eigen::Index f = 0; f < d.triangles.rows(); ++f) {
      // kVtkTri6 and VTK_LAGRANGE_TRIANGLE keep the internal order.
      for (int k = 0; k < pf; ++k) row[static_cast<std::size_t>(k)] = d.triangles(f, k);
      file.write(row.data(), sizeof(std::int64_t) * static_cast<std::size_t>(pf));
    }
    w.binary<std::uint64_t>(sizes[2]);
    std::int64_t end = 0;
    for (std::uint64_t c = 0; c < nc; ++c) {
      end += c < nt ? pt : pf;
      w.binary<std::int64_t>(end);
    }
    w.binary<std::uint64_t>(sizes[3]);
    const std::uint8_t tet_type = d.order >= 3 ? 71 : d.order == 2 ? 24 : 10;
    const std::uint8_t tri_type = d.order >= 3 ? 69 : d.order == 2 ? 22 : 5;
    for (std::uint64_t c = 0; c < nc; ++c) w.binary<std::uint8_t>(c < nt ? tet_type : tri_type);
    w.binary<std::uint64_t>(sizes[4]);
    for (std::uint64_t c = 0; c < nc; ++c)
      w.binary<std::int32_t>(c < nt ? d.tet_region(static_cast<Eigen::Index>(c)) : 0);
    w.binary<std::uint64_t>(sizes[5]);
    for (std::uint64_t c = 0; c < nc; ++c)
      w.binary<std::int32_t>(c < nt ? 0 : d.triangle_face(static_cast<Eigen::Index>(c - nt)));
    if (partitioned) {
      const Tags triangle_partition = detail::triangle_partitions(d);
      w.binary<std::uint64_t>(sizes[6]);
      for (std::uint64_t c = 0; c < nc; ++c)
        w.binary<std::int32_t>(c < nt ? d.tet_partition(static_cast<Eigen::Index>(c))
                                      : triangle_partition(static_cast<Eigen::Index>(c - nt)));
    }
    w << "\n</AppendedData>\n</VTKFile>\n";
  });
}

}  // namespace curvemesh::io
