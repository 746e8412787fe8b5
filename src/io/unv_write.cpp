// I-DEAS universal (.unv) writer, see curvemesh/io/formats.h.
#include <map>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/io/formats.h"
#include "curvemesh/io/node_ordering.h"
#include "real_format.h"
#include "text_writer.h"

namespace curvemesh::io {
namespace {

void begin(detail::TextWriter& w, int dataset) {
  w << "    -1\n";
  w.padded(dataset, 6);
  w << '\n';
}
void finish(detail::TextWriter& w) { w << "    -1\n"; }

/// FORTRAN 1P3D25.16 (dataset 2411): scientific with a D exponent, at most 24 characters so that a
/// blank separates the columns for the readers that split on blanks (SMESH, meshio).
void coordinate(detail::TextWriter& w, double x) {
  const auto text = detail::format_real(x, 24, {'D', true});
  w.padded(text.view(), 25);
}

void element(detail::TextWriter& w, int label, int descriptor, const int* nodes, int n) {
  const int fields[6] = {label, descriptor, 1, 1, 7, n};
  for (int v : fields) w.padded(v, 10);
  w << '\n';
  for (int k = 0; k < n; ++k) {
    w.padded(nodes[k] + 1, 10);
    if (k % 8 == 7 || k + 1 == n) w << '\n';
  }
}

void group(detail::TextWriter& w, int number, const std::string& name, const std::vector<int>& elems) {
  const int fields[8] = {number, 0, 0, 0, 0, 0, 0, static_cast<int>(elems.size())};
  for (int v : fields) w.padded(v, 10);
  w << '\n' << std::string_view(name) << '\n';
  for (std::size_t i = 0; i < elems.size(); ++i) {
    w.padded(8, 10);  // entity type 8 = finite element
    w.padded(elems[i], 10);
    w.padded(0, 10);
    w.padded(0, 10);
    if (i % 2 == 1 || i + 1 == elems.size()) w << '\n';
  }
}

}  // namespace

void write_unv(const std::string& path, const VolumeMeshData& d) {
  validate(d);
  CURVEMESH_VERIFY(d.order <= 2, Stage::io, ExitCode::usage,
                   "cannot write " << path << ": I-DEAS .unv has no tetrahedron of order " << d.order
                                   << " (descriptor 118 is its highest); write .msh, .vtu or .mesh");
  const int nt = static_cast<int>(d.tets.rows());
  std::map<int, std::vector<int>> face_elems, region_elems;
  for (int t = 0; t < nt; ++t) region_elems[d.tet_region(t)].push_back(t + 1);
  for (int f = 0; f < d.triangles.rows(); ++f) face_elems[d.triangle_face(f)].push_back(nt + f + 1);
  write_file_atomically(path, [&](AtomicFile& file) {
    detail::TextWriter w(file);
    begin(w, 2411);
    for (Eigen::Index v = 0; v < d.nodes.rows(); ++v) {
      const long long fields[4] = {v + 1, 1, 1, 11};
      for (long long x : fields) w.padded(x, 10);
      w << '\n';
      for (int k = 0; k < 3; ++k) coordinate(w, d.nodes(v, k));
      w << '\n';
    }
    finish(w);
    begin(w, 2412);
    int row[10];
    for (int t = 0; t < nt; ++t) {
      if (d.order == 2) {
        to_format(kUnvTet10, &d.tets(t, 0), row);
        element(w, t + 1, 118, row, 10);
      } else {
        to_format(kUnvTet4, &d.tets(t, 0), row);
        element(w, t + 1, 111, row, 4);
      }
    }
    for (int f = 0; f < d.triangles.rows(); ++f) {
      if (d.order == 2) {
        to_format(kUnvTri6, &d.triangles(f, 0), row);
        element(w, nt + f + 1, 92, row, 6);
      } else {
        to_format(kUnvTri3, &d.triangles(f, 0), row);
        element(w, nt + f + 1, 91, row, 3);
      }
    }
    finish(w);
    begin(w, 2467);
    int number = 1;
    for (const auto& [face, elems] : face_elems) group(w, number++, group_name(d, true, face, true), elems);
    for (const auto& [region, elems] : region_elems)
      group(w, number++, group_name(d, false, region, true), elems);
    finish(w);
  });
}

}  // namespace curvemesh::io
