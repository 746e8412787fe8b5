// mesh_volume(): TetGen 1.5 (library mode) on a closed surface mesh, then identification of
// TetGen's attribute regions with the CAD solids from the sides of the boundary triangles.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <sstream>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/volume/volume.h"
#include "volume/tet_faces.h"
#include "volume/tetgen_process.h"

namespace curvemesh {
namespace {

[[noreturn]] void fail(const std::string& message) {
  throw Error(Stage::volume, ExitCode::meshing, "volume meshing: " + message);
}

struct TriKeyHash {
  size_t operator()(const std::array<int, 3>& k) const {
    uint64_t h = 1469598103934665603ull;
    for (int v : k) h = (h ^ static_cast<uint32_t>(v)) * 1099511628211ull;
    return static_cast<size_t>(h ^ (h >> 29));
  }
};
using TriIndex = std::unordered_map<std::array<int, 3>, int, TriKeyHash>;

std::array<int, 3> sorted_key(int a, int b, int c) {
  std::array<int, 3> k = {a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

std::string face_name(const SurfaceMesh& s, int tri) {
  std::ostringstream os;
  os << "triangle " << tri << " of face " << s.triangle_face(tri);
  return os.str();
}

// Index checks, classification sizes, degenerate / duplicate triangles, unused vertices.
TriIndex check_surface(const SurfaceMesh& s, const std::vector<std::vector<int>>& face_solids) {
  const int nv = static_cast<int>(s.vertices.rows()), nt = static_cast<int>(s.triangles.rows());
  if (nv < 4 || nt < 4) fail("surface mesh has too few vertices or triangles");
  if (s.triangle_face.size() != nt) fail("triangle_face size differs from the triangle count");
  if (s.vertex_on.dim.size() != nv || s.vertex_on.entity.size() != nv ||
      s.vertex_on.param.rows() != nv)
    fail("vertex_on arrays must have one row per surface vertex");
  if (s.segment_curve.size() != s.curve_segments.rows())
    fail("segment_curve size differs from the curve segment count");
  if (!s.vertices.allFinite()) fail("surface has non-finite vertex coordinates");
  for (size_t f = 0; f < face_solids.size(); ++f) {
    const auto& fs = face_solids[f];
    bool ok = (fs.size() == 1 && fs[0] >= 1) ||
              (fs.size() == 2 && fs[0] >= 1 && fs[1] >= 1 && fs[0] != fs[1]);
    if (!ok) fail("face_solids of face " + std::to_string(f + 1) + " must be {s} or {s0, s1 != s0}");
  }
  TriIndex index;
  index.reserve(2 * nt);
  std::vector<char> used(nv, 0);
  for (int t = 0; t < nt; ++t) {
    const int a = s.triangles(t, 0), b = s.triangles(t, 1), c = s.triangles(t, 2);
    const int f = s.triangle_face(t);
    if (f < 1 || f > static_cast<int>(face_solids.size()))
      fail(face_name(s, t) + ": face id has no face_solids entry");
    if (std::min({a, b, c}) < 0 || std::max({a, b, c}) >= nv)
      fail(face_name(s, t) + ": vertex index out of range");
    if (a == b || b == c || c == a) fail(face_name(s, t) + " is degenerate (repeated vertex)");
    if (!index.emplace(sorted_key(a, b, c), t).second)
      fail(face_name(s, t) + " duplicates triangle " + std::to_string(index[sorted_key(a, b, c)]) +
           " (an interface face must appear once)");
    used[a] = used[b] = used[c] = 1;
  }
  for (int v = 0; v < nv; ++v)
    if (!used[v]) fail("surface vertex " + std::to_string(v) + " belongs to no triangle");
  return index;
}

// Every solid's boundary, oriented out of that solid, must be closed: each directed edge (a,b)
// occurs as often as (b,a). Catches open surfaces and flipped faces before TetGen runs.
void check_closed(const SurfaceMesh& s, const std::vector<std::vector<int>>& face_solids) {
  struct DirEdge {
    int solid, lo, hi, sign;  // sign +1 for lo->hi, -1 for hi->lo
    bool operator<(const DirEdge& o) const {
      return std::tie(solid, lo, hi) < std::tie(o.solid, o.lo, o.hi);
    }
  };
  std::vector<DirEdge> edges;
  edges.reserve(6 * s.triangles.rows());
  for (int t = 0; t < s.triangles.rows(); ++t) {
    const auto& fs = face_solids[s.triangle_face(t) - 1];
    for (size_t side = 0; side < fs.size(); ++side)
      for (int e = 0; e < 3; ++e) {
        int a = s.triangles(t, kTriEdge[e][0]), b = s.triangles(t, kTriEdge[e][1]);
        if (side == 1) std::swap(a, b);  // seen from solid s1 the triangle is reversed
        edges.push_back(a < b ? DirEdge{fs[side], a, b, +1} : DirEdge{fs[side], b, a, -1});
      }
  }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size();) {
    size_t k = i;
    int balance = 0;
    for (; k < edges.size() && !(edges[i] < edges[k]); ++k) balance += edges[k].sign;
    if (balance != 0) {
      std::ostringstream os;
      os << "the boundary of solid " << edges[i].solid << " is open or inconsistently oriented at"
         << " edge (" << edges[i].lo << ", " << edges[i].hi << ")";
      fail(os.str());
    }
    i = k;
  }
}

}  // namespace

std::string tetgen_switches(const VolumeOptions& o) {
  // p: PLC; Y: keep the surface; M: never merge coplanar facets or close vertices; J: keep every
  // input point (no renumbering); Q: quiet; z: 0-based; n: neighbours; A: region attributes;
  // F: no face output (unused).
  std::string s = "pYMJQznAF";
  char num[64];
  if (o.radius_edge_ratio > 0 || o.min_dihedral_deg > 0) {
    std::snprintf(num, sizeof num, "q%g/%g", o.radius_edge_ratio > 0 ? o.radius_edge_ratio : 0.0,
                  o.min_dihedral_deg > 0 ? o.min_dihedral_deg : 0.0);
    s += num;
  }
  if (o.max_volume > 0) {
    std::snprintf(num, sizeof num, "a%g", o.max_volume);
    s += num;
  }
  std::snprintf(num, sizeof num, "O%d", o.optimisation_level);
  s += num;
  return s;
}

TetMesh mesh_volume(const SurfaceMesh& surface, const std::vector<std::vector<int>>& face_solids,
                    const VolumeOptions& options, const Log& log) {
  Stopwatch clock;
  if (!options.keep_surface) fail("keep_surface = false is not supported (curving needs -Y)");
  if (options.optimisation_level < 0 || options.optimisation_level > 10)
    fail("optimisation_level must be in 0..10");
  if (options.split_min_boundary_faces < 1 || options.split_min_boundary_faces > 5)
    fail("split_min_boundary_faces must be in 1..5");
  if (!(options.max_volume >= 0) || !std::isfinite(options.max_volume))
    fail("max_volume must be finite and >= 0");
  const TriIndex tri_index = check_surface(surface, face_solids);
  check_closed(surface, face_solids);

  const int nvs = static_cast<int>(surface.vertices.rows());
  Stopwatch tetgen_clock;
  TetgenOutput out = run_tetgen(surface, options);
  const double tetgen_seconds = tetgen_clock.seconds();
  log.verbose("volume: TetGen ran in " + out.helper);
  if (!out.printed.empty() && log.enabled(LogLevel::verbose))
    log.verbose("TetGen output:\n" + out.printed);

  // --- Vertices: the input points must come first, unchanged.
  const Points& pts = out.points;
  if (pts.rows() < nvs) fail("TetGen returned fewer points than given");
  if (pts.topRows(nvs) != surface.vertices)
    fail("TetGen did not keep the input points first and unchanged");
  const int np = static_cast<int>(pts.rows()), nt = static_cast<int>(out.tets.rows());
  if (nt <= 0) fail("TetGen returned no tetrahedra");

  // --- Tets: orient positively (swap corners 2,3 and their neighbours if needed).
  Tets& tets = out.tets;
  Tets& nbr = out.neighbors;
  for (int t = 0; t < nt; ++t) {
    for (int j = 0; j < 4; ++j)
      if (tets(t, j) < 0 || tets(t, j) >= np || nbr(t, j) < -1 || nbr(t, j) >= nt)
        fail("TetGen returned an out-of-range index");
    auto vol = [&] {
      return tet_volume(pts.row(tets(t, 0)), pts.row(tets(t, 1)), pts.row(tets(t, 2)),
                               pts.row(tets(t, 3)));
    };
    if (vol() < 0) {
      std::swap(tets(t, 2), tets(t, 3));
      std::swap(nbr(t, 2), nbr(t, 3));
    }
    if (!(vol() > 0)) fail("TetGen produced a degenerate tet " + std::to_string(t));
  }

  // --- TetGen regions (distinct attribute values, numbered in increasing value order).
  const std::vector<double>& attrs = out.attributes;
  std::vector<double> values = attrs;
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  std::vector<int> rid(nt);
  for (int t = 0; t < nt; ++t)
    rid[t] = static_cast<int>(std::lower_bound(values.begin(), values.end(), attrs[t]) - values.begin());

  // --- Sides of every input triangle: region-boundary faces must all be input triangles.
  const int ntri = static_cast<int>(surface.triangles.rows());
  std::vector<int> behind(ntri, -1), front(ntri, -1);  // tet behind / in front of the normal
  for (int t = 0; t < nt; ++t)
    for (int j = 0; j < 4; ++j) {
      const int n = nbr(t, j);
      if (n >= 0 && rid[n] == rid[t]) continue;
      const auto& lf = kTetFaceOut[j];
      const int a = tets(t, lf[0]), b = tets(t, lf[1]), c = tets(t, lf[2]);
      auto it = tri_index.find(sorted_key(a, b, c));
      if (it == tri_index.end()) {
        std::ostringstream os;
        os << "TetGen region boundary face (" << a << ", " << b << ", " << c
           << ") is not a surface triangle: the surface is probably self-intersecting (or TetGen"
           << " modified the boundary despite -Y)";
        fail(os.str());
      }
      const int k = it->second;
      const bool out_of_t = same_cyclic_order(a, b, c, surface.triangles(k, 0),
                                              surface.triangles(k, 1), surface.triangles(k, 2));
      int& slot = out_of_t ? behind[k] : front[k];
      if (slot >= 0) fail(face_name(surface, k) + " has two tets on the same side");
      slot = t;
    }

  // --- Vote: which solid (0 = outside / cavity) each TetGen region is.
  const int nr = static_cast<int>(values.size());
  std::vector<int> region_solid(nr, -1), region_witness(nr, -1);
  auto vote = [&](int region, int solid, int tri) {
    if (region_solid[region] < 0) {
      region_solid[region] = solid;
      region_witness[region] = tri;
    } else if (region_solid[region] != solid) {
      auto name = [](int s) { return s == 0 ? std::string("outside") : "solid " + std::to_string(s); };
      fail("one TetGen region is seen as " + name(region_solid[region]) + " from " +
           face_name(surface, region_witness[region]) + " and as " + name(solid) + " from " +
           face_name(surface, tri) + " (inconsistent face_solids or orientation)");
    }
  };
  for (int k = 0; k < ntri; ++k) {
    const auto& fs = face_solids[surface.triangle_face(k) - 1];
    if (behind[k] < 0)
      fail(face_name(surface, k) + " has no tet behind it (wrong orientation or open surface)");
    vote(rid[behind[k]], fs[0], k);
    if (front[k] >= 0)
      vote(rid[front[k]], fs.size() == 2 ? fs[1] : 0, k);
    else if (fs.size() == 2)
      fail(face_name(surface, k) + " is an interface but has no tet on the side of solid " +
           std::to_string(fs[1]));
  }
  for (int r = 0; r < nr; ++r)
    if (region_solid[r] < 0) fail("a TetGen region touches no surface triangle");

  // --- Output: drop outside regions (cavities), compact interior vertices in TetGen order.
  TetMesh m;
  std::vector<int> vmap(np, -1);
  std::vector<int> vregion(np, 0);
  for (int v = 0; v < nvs; ++v) vmap[v] = v;
  int nv = nvs, nkept = 0;
  for (int t = 0; t < nt; ++t) {
    const int solid = region_solid[rid[t]];
    if (solid == 0) continue;
    ++nkept;
    for (int j = 0; j < 4; ++j) {
      const int v = tets(t, j);
      if (v < nvs) continue;
      if (vmap[v] < 0) {
        vmap[v] = nv++;
        vregion[v] = solid;
      } else if (vregion[v] != solid) {
        fail("Steiner point " + std::to_string(v) + " is shared by solids " +
             std::to_string(vregion[v]) + " and " + std::to_string(solid));
      }
    }
  }
  m.vertices.resize(nv, 3);
  m.vertex_on.dim.resize(nv);
  m.vertex_on.entity.resize(nv);
  m.vertex_on.param = Params::Zero(nv, 2);
  m.vertices.topRows(nvs) = surface.vertices;
  m.vertex_on.dim.head(nvs) = surface.vertex_on.dim;
  m.vertex_on.entity.head(nvs) = surface.vertex_on.entity;
  m.vertex_on.param.topRows(nvs) = surface.vertex_on.param;
  for (int v = nvs; v < np; ++v)
    if (vmap[v] >= 0) {
      m.vertices.row(vmap[v]) = pts.row(v);
      m.vertex_on.dim(vmap[v]) = 3;
      m.vertex_on.entity(vmap[v]) = vregion[v];
    }
  m.tets.resize(nkept, 4);
  m.tet_region.resize(nkept);
  for (int t = 0, i = 0; t < nt; ++t) {
    const int solid = region_solid[rid[t]];
    if (solid == 0) continue;
    for (int j = 0; j < 4; ++j) m.tets(i, j) = vmap[tets(t, j)];
    m.tet_region(i++) = solid;
  }
  m.boundary_triangles = surface.triangles;
  m.boundary_face = surface.triangle_face;
  m.curve_segments = surface.curve_segments;
  m.segment_curve = surface.segment_curve;

  int split = 0;
  if (options.split_boundary_tets) {
    const BoundaryTetCounts before = count_boundary_tets(m);
    int ridges = 0;
    if (options.split_min_boundary_faces <= 2) m = split_ridge_edges(m, &ridges);
    m = split_tets_with_boundary_faces(m, options.split_min_boundary_faces, true, &split);
    if (log.enabled(LogLevel::verbose)) {
      std::ostringstream v;
      v << "volume: tets with 0..4 boundary faces: " << before.by_faces[0] << " " << before.by_faces[1] << " "
        << before.by_faces[2] << " " << before.by_faces[3] << " " << before.by_faces[4] << ", "
        << before.all_edges_on_boundary << " with all edges on the boundary; " << ridges << " ridge edges split, "
        << split
        << " split at their centroid, now " << count_boundary_tets(m).all_edges_on_boundary
        << " with all edges on the boundary";
      log.verbose(v.str());
    }
  }

  std::ostringstream os;
  os << "volume: " << m.tets.rows() << " tets, " << m.vertices.rows() << " vertices (" << (m.vertices.rows() - nvs)
     << " interior, " << split << " boundary tets split), "
     << std::count_if(region_solid.begin(), region_solid.end(), [](int s) { return s > 0; })
     << " regions kept of " << nr << ", TetGen -" << tetgen_switches(options) << ", "
     << clock.seconds() << " s (TetGen " << tetgen_seconds << " s)";
  log.info(os.str());
  return m;
}

}  // namespace curvemesh
