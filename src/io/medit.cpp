// Medit .mesh writer and reader, see curvemesh/io/formats.h.
#include <algorithm>
#include <array>
#include <cctype>
#include <string>
#include <string_view>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/io/formats.h"
#include "curvemesh/io/node_ordering.h"
#include "text_reader.h"
#include "text_writer.h"

namespace curvemesh::io {
namespace {

/// Bezier (degree-2 barycentric) index of internal node i of a tet (N=4) or triangle (N=3).
template <int N>
std::array<int, N> internal_bezier(int i) {
  std::array<int, N> b{};
  if (i < N) {
    b[static_cast<std::size_t>(i)] = 2;
  } else {
    const int* e = N == 4 ? kTetEdge[i - 4] : kTriEdge[i - 3];
    b[static_cast<std::size_t>(e[0])] = 1;
    b[static_cast<std::size_t>(e[1])] = 1;
  }
  return b;
}

// Elements of orders 3..kMaxWriteOrder as a file lists them, and the file's ordering of each:
// slot k of a TetrahedraP<p> (TrianglesP<p>) row is internal node slot[k] (empty: no ordering read).
struct HighOrderElements {
  std::array<IndexMatrix, kMaxWriteOrder + 1> tets, triangles;
  std::array<Tags, kMaxWriteOrder + 1> tet_ref, triangle_ref;
  std::array<std::vector<int>, kMaxWriteOrder + 1> tet_slot, triangle_slot;
};

// The order 3..kMaxWriteOrder of a keyword "<prefix>P<p>[Ordering]", else 0.
int high_order_of(std::string_view kw, std::string_view prefix, bool ordering) {
  const std::string_view tail = ordering ? "Ordering" : "";
  if (kw.size() != prefix.size() + 2 + tail.size() || kw.substr(0, prefix.size()) != prefix ||
      kw[prefix.size()] != 'P' || kw.substr(prefix.size() + 2) != tail)
    return 0;
  const int p = kw[prefix.size() + 1] - '0';
  return p >= 3 && p <= kMaxWriteOrder ? p : 0;
}

// Internal order of the high-order elements (each row through its ordering); fails on a missing
// ordering (libMeshb defines no default order above P2) or on a second order.
void assign_high_order(const HighOrderElements& h, detail::Cursor& c, VolumeMeshData& d) {
  for (int p = 3; p <= kMaxWriteOrder; ++p) {
    const auto u = static_cast<std::size_t>(p);
    if (h.tets[u].rows() == 0 && h.triangles[u].rows() == 0) continue;
    if (d.order != 1 || d.tets.rows() > 0 || d.triangles.rows() > 0) c.fail("mixes elements of different orders");
    auto reorder = [&](const IndexMatrix& rows, const std::vector<int>& slot, const char* what, IndexMatrix& out) {
      if (rows.rows() > 0 && slot.empty())
        c.fail(std::string(what) + "P" + std::to_string(p) + " without its " + what + "P" + std::to_string(p) +
               "Ordering (libMeshb has no default order above P2)");
      out.resize(rows.rows(), rows.cols());
      for (Eigen::Index e = 0; e < rows.rows(); ++e)
        for (Eigen::Index k = 0; k < rows.cols(); ++k) out(e, slot[static_cast<std::size_t>(k)]) = rows(e, k);
    };
    d.order = p;
    reorder(h.tets[u], h.tet_slot[u], "Tetrahedra", d.tets);
    reorder(h.triangles[u], h.triangle_slot[u], "Triangles", d.triangles);
    d.tet_region = h.tet_ref[u];
    d.triangle_face = h.triangle_ref[u];
  }
}

}  // namespace

void write_medit(const std::string& path, const VolumeMeshData& d) {
  validate(d);
  const Eigen::Index n = d.nodes.rows();
  // Corner nodes first (NumberOfP1Dofs counts them): renumber only if needed.
  std::vector<int> file_id(static_cast<std::size_t>(n));
  std::vector<char> corner(static_cast<std::size_t>(n), 0);
  for (Eigen::Index t = 0; t < d.tets.rows(); ++t)
    for (int k = 0; k < 4; ++k) corner[static_cast<std::size_t>(d.tets(t, k))] = 1;
  for (Eigen::Index f = 0; f < d.triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) corner[static_cast<std::size_t>(d.triangles(f, k))] = 1;
  int corners = 0;
  for (char c : corner) corners += c;
  int next_corner = 0, next_other = corners;
  for (std::size_t v = 0; v < file_id.size(); ++v)
    file_id[v] = corner[v] ? next_corner++ : next_other++;
  std::vector<int> node_of(static_cast<std::size_t>(n));
  for (std::size_t v = 0; v < file_id.size(); ++v) node_of[static_cast<std::size_t>(file_id[v])] = static_cast<int>(v);

  write_file_atomically(path, [&](AtomicFile& file) {
    detail::TextWriter w(file);
    w << "MeshVersionFormatted 2\n\nDimension 3\n\n";
    if (d.order >= 2) w << "Order " << d.order << "\n\nNumberOfP1Dofs " << corners << "\n\n";
    w << "Vertices\n" << n << '\n';
    for (int v : node_of) w << d.nodes(v, 0) << ' ' << d.nodes(v, 1) << ' ' << d.nodes(v, 2) << " 0\n";
    if (d.order == 2) {
      w << "\nTrianglesP2Ordering\n6\n";
      for (const auto& b : kMeditTri6Bezier) w << b[0] << ' ' << b[1] << ' ' << b[2] << '\n';
      w << "\nTetrahedraP2Ordering\n10\n";
      for (const auto& b : kMeditTet10Bezier) w << b[0] << ' ' << b[1] << ' ' << b[2] << ' ' << b[3] << '\n';
    }
    // Orders 3, 4: the internal order itself, named by the ordering keywords.
    const std::string p = std::to_string(d.order);
    if (d.order >= 3) {
      const std::vector<MultiIndex> tri = tri_lattice(d.order), tet = tet_lattice(d.order);
      w << "\nTrianglesP" << p << "Ordering\n" << tri.size() << '\n';
      for (const auto& b : tri) w << b[0] << ' ' << b[1] << ' ' << b[2] << '\n';
      w << "\nTetrahedraP" << p << "Ordering\n" << tet.size() << '\n';
      for (const auto& b : tet) w << b[0] << ' ' << b[1] << ' ' << b[2] << ' ' << b[3] << '\n';
    }
    std::vector<int> row(static_cast<std::size_t>(d.nodes_per_tet()));
    w << (d.order == 1 ? "\nTriangles\n" : "\nTrianglesP" + p + "\n") << d.triangles.rows() << '\n';
    for (Eigen::Index f = 0; f < d.triangles.rows(); ++f) {
      if (d.order == 2) {
        to_format(kMeditTri6, &d.triangles(f, 0), row.data());
      } else {
        for (int k = 0; k < d.nodes_per_triangle(); ++k) row[static_cast<std::size_t>(k)] = d.triangles(f, k);
      }
      for (int k = 0; k < d.nodes_per_triangle(); ++k) w << file_id[static_cast<std::size_t>(row[static_cast<std::size_t>(k)])] + 1 << ' ';
      w << d.triangle_face(f) << '\n';
    }
    w << (d.order == 1 ? "\nTetrahedra\n" : "\nTetrahedraP" + p + "\n") << d.tets.rows() << '\n';
    for (Eigen::Index t = 0; t < d.tets.rows(); ++t) {
      if (d.order == 2) {
        to_format(kMeditTet10, &d.tets(t, 0), row.data());
      } else {
        for (int k = 0; k < d.nodes_per_tet(); ++k) row[static_cast<std::size_t>(k)] = d.tets(t, k);
      }
      for (int k = 0; k < d.nodes_per_tet(); ++k) w << file_id[static_cast<std::size_t>(row[static_cast<std::size_t>(k)])] + 1 << ' ';
      w << d.tet_region(t) << '\n';
    }
    w << "\nEnd\n";
  });
}

VolumeMeshData read_medit(const std::string& path, MixedVolumeElements* mixed) {
  const std::string data = detail::load_file(path);
  detail::Cursor c(data, path);
  VolumeMeshData d;
  IndexMatrix tri3, tri6, tet4, tet10;
  Tags ref3, ref6, ref4, ref10;
  // file slot -> internal index, default = libMeshb's default order.
  std::array<int, 6> tri_slot_to_internal{};
  std::array<int, 10> tet_slot_to_internal{};
  for (int i = 0; i < 6; ++i) tri_slot_to_internal[static_cast<std::size_t>(kMeditTri6[static_cast<std::size_t>(i)])] = i;
  for (int i = 0; i < 10; ++i) tet_slot_to_internal[static_cast<std::size_t>(kMeditTet10[static_cast<std::size_t>(i)])] = i;
  HighOrderElements high;
  bool have_vertices = false;
  auto elements = [&](int per, IndexMatrix& e, Tags& ref) {
    const int m = c.integer<int>();
    e.resize(m, per);
    ref.resize(m);
    for (int i = 0; i < m; ++i) {
      for (int k = 0; k < per; ++k) e(i, k) = c.integer<int>() - 1;
      ref(i) = c.integer<int>();
    }
  };
  auto ordering = [&](auto& slot_to_internal, auto bezier_of) {
    const int m = c.integer<int>();
    constexpr int dims = std::tuple_size_v<decltype(bezier_of(0))>;
    if (m != static_cast<int>(slot_to_internal.size())) c.fail("unexpected P2 ordering size");
    for (int k = 0; k < m; ++k) {
      std::array<int, dims> b{};
      for (auto& x : b) x = c.integer<int>();
      int found = -1;
      for (int i = 0; i < m; ++i)
        if (bezier_of(i) == b) found = i;
      if (found < 0) c.fail("invalid P2 ordering entry");
      slot_to_internal[static_cast<std::size_t>(k)] = found;
    }
  };
  // An order-p ordering: Bezier indices (3 or 4 per slot, summing to p) of tri_lattice / tet_lattice.
  auto high_ordering = [&](int p, bool tet, std::vector<int>& slot) {
    const std::vector<MultiIndex> lattice = tet ? tet_lattice(p) : tri_lattice(p);
    const LatticeRank rank(p, lattice);
    if (c.integer<int>() != static_cast<int>(lattice.size())) c.fail("unexpected P" + std::to_string(p) + " ordering size");
    std::vector<char> seen(lattice.size(), 0);
    slot.assign(lattice.size(), -1);
    for (int& s : slot) {
      MultiIndex a{0, 0, 0, 0};
      int sum = 0;
      for (int k = 0; k < (tet ? 4 : 3); ++k) sum += a[static_cast<std::size_t>(k)] = c.integer<int>();
      if (sum != p || *std::min_element(a.begin(), a.end()) < 0 || seen[static_cast<std::size_t>(s = rank(a))]++)
        c.fail("invalid P" + std::to_string(p) + " ordering entry");
    }
  };
  while (!c.at_end()) {
    const std::string_view kw = c.token();
    if (const int p = high_order_of(kw, "Tetrahedra", false)) {
      elements(tet_node_count(p), high.tets[static_cast<std::size_t>(p)], high.tet_ref[static_cast<std::size_t>(p)]);
      continue;
    }
    if (const int p = high_order_of(kw, "Triangles", false)) {
      elements(tri_node_count(p), high.triangles[static_cast<std::size_t>(p)], high.triangle_ref[static_cast<std::size_t>(p)]);
      continue;
    }
    if (const int p = high_order_of(kw, "Tetrahedra", true)) {
      high_ordering(p, true, high.tet_slot[static_cast<std::size_t>(p)]);
      continue;
    }
    if (const int p = high_order_of(kw, "Triangles", true)) {
      high_ordering(p, false, high.triangle_slot[static_cast<std::size_t>(p)]);
      continue;
    }
    if (kw[0] == '#') {
      c.skip_line();
    } else if (kw == "End") {
      break;
    } else if (kw == "MeshVersionFormatted" || kw == "Dimension" || kw == "Order" ||
               kw == "NumberOfP1Dofs") {
      const int v = c.integer<int>();
      if (kw == "Dimension" && v != 3) c.fail("only 3D meshes are supported");
    } else if (kw == "Vertices") {
      const int m = c.integer<int>();
      d.nodes.resize(m, 3);
      for (int i = 0; i < m; ++i) {
        for (int k = 0; k < 3; ++k) d.nodes(i, k) = c.real();
        c.integer<int>();
      }
      have_vertices = true;
    } else if (kw == "Triangles") {
      elements(3, tri3, ref3);
    } else if (kw == "Tetrahedra") {
      elements(4, tet4, ref4);
    } else if (kw == "TrianglesP2") {
      elements(6, tri6, ref6);
    } else if (kw == "TetrahedraP2") {
      elements(10, tet10, ref10);
    } else if (mixed && kw == "Prisms") {
      elements(6, mixed->prisms, mixed->prism_region);
      mixed->prism_entity = mixed->prism_region;
    } else if (mixed && kw == "Pyramids") {
      elements(5, mixed->pyramids, mixed->pyramid_region);
      mixed->pyramid_entity = mixed->pyramid_region;
    } else if (mixed && kw == "Hexahedra") {
      IndexMatrix hexes;
      Tags refs;
      elements(8, hexes, refs);
      mixed->other += static_cast<std::size_t>(hexes.rows());
    } else if (kw == "TrianglesP2Ordering") {
      ordering(tri_slot_to_internal, internal_bezier<3>);
    } else if (kw == "TetrahedraP2Ordering") {
      ordering(tet_slot_to_internal, internal_bezier<4>);
    } else if (std::isalpha(static_cast<unsigned char>(kw[0]))) {
      const int m = c.integer<int>();  // unknown keyword: a count, then one entry per line
      c.skip_line();
      for (int i = 0; i < m; ++i) c.skip_line();
    } else {
      c.fail("unexpected token '" + std::string(kw) + "'");
    }
  }
  if (!have_vertices) c.fail("no Vertices");
  if (tet10.rows() > 0 || tri6.rows() > 0) {
    if (tet4.rows() > 0 || tri3.rows() > 0) c.fail("mixes P1 and P2 elements");
    d.order = 2;
    d.tets.resize(tet10.rows(), 10);
    for (Eigen::Index t = 0; t < tet10.rows(); ++t)
      for (int k = 0; k < 10; ++k) d.tets(t, tet_slot_to_internal[static_cast<std::size_t>(k)]) = tet10(t, k);
    d.triangles.resize(tri6.rows(), 6);
    for (Eigen::Index f = 0; f < tri6.rows(); ++f)
      for (int k = 0; k < 6; ++k) d.triangles(f, tri_slot_to_internal[static_cast<std::size_t>(k)]) = tri6(f, k);
    d.tet_region = ref10.size() ? ref10 : Tags(0);
    d.triangle_face = ref6.size() ? ref6 : Tags(0);
  } else {
    d.order = 1;
    d.tets = tet4.rows() ? tet4 : IndexMatrix(0, 4);
    d.triangles = tri3.rows() ? tri3 : IndexMatrix(0, 3);
    d.tet_region = ref4;
    d.triangle_face = ref3;
  }
  assign_high_order(high, c, d);
  d.tet_region.resize(d.tets.rows());
  d.triangle_face.resize(d.triangles.rows());
  try {
    validate(d);
  } catch (const Error& e) {
    c.fail(e.what());
  }
  return d;
}

}  // namespace curvemesh::io
