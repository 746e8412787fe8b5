// Pure helpers on linear tet meshes: signed volumes and boundary-face extraction.
#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/core/tet_faces.h"
#include "curvemesh/volume/volume.h"
#include "volume/tet_faces.h"

namespace curvemesh {

double mesh_volume_sum(const Points& vertices, const Tets& tets) {
  return tet_volumes(vertices, tets).sum();
}

namespace {

std::array<int, 3> rotate_min_first(int a, int b, int c) {
  if (a <= b && a <= c) return {a, b, c};
  if (b <= a && b <= c) return {b, c, a};
  return {c, a, b};
}

}  // namespace

Tris canonical_triangles(const Tris& triangles) {
  std::vector<std::array<int, 3>> rows(triangles.rows());
  for (Eigen::Index i = 0; i < triangles.rows(); ++i)
    rows[i] = rotate_min_first(triangles(i, 0), triangles(i, 1), triangles(i, 2));
  std::sort(rows.begin(), rows.end());
  Tris out(triangles.rows(), 3);
  for (size_t i = 0; i < rows.size(); ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = rows[i][j];
  return out;
}

Tris boundary_faces(const Tets& tets, const Tags& tet_region, Tags* region_inside,
                    Tags* region_outside) {
  const bool regions = tet_region.size() > 0;
  CURVEMESH_VERIFY(!regions || tet_region.size() == tets.rows(), Stage::volume, ExitCode::meshing,
                   "boundary_faces: tet_region has " << tet_region.size() << " entries for "
                                                     << tets.rows() << " tets");
  const TetFaces matched = match_tet_faces(tets);
  if (!matched.overshared.empty()) {
    const auto& [key, count] = matched.overshared.front();
    throw Error(Stage::volume, ExitCode::meshing,
                "boundary_faces: face (" + std::to_string(key[0]) + ", " + std::to_string(key[1]) + ", " +
                    std::to_string(key[2]) + ") is shared by " + std::to_string(count) + " tets");
  }
  struct Out {
    std::array<int, 3> tri;
    int in, out;
  };
  std::vector<Out> result;
  auto region_of = [&](int t) { return regions ? tet_region(t) : 0; };
  for (const TetFace& f : matched.faces) {
    int own = 0, other = 0;
    bool keep = f.tet[1] < 0;
    if (!keep && regions && region_of(f.tet[0]) != region_of(f.tet[1])) {
      keep = true;
      if (region_of(f.tet[1]) < region_of(f.tet[0])) own = 1;
      other = region_of(f.tet[1 - own]);
    }
    if (keep) {
      const int t = f.tet[own];
      const auto& lf = kTetFaceOut[f.local[own]];
      result.push_back({rotate_min_first(tets(t, lf[0]), tets(t, lf[1]), tets(t, lf[2])), region_of(t), other});
    }
  }
  std::sort(result.begin(), result.end(), [](const Out& a, const Out& b) { return a.tri < b.tri; });

  Tris out(result.size(), 3);
  if (region_inside) region_inside->resize(result.size());
  if (region_outside) region_outside->resize(result.size());
  for (size_t i = 0; i < result.size(); ++i) {
    for (int j = 0; j < 3; ++j) out(i, j) = result[i].tri[j];
    if (region_inside) (*region_inside)(i) = result[i].in;
    if (region_outside) (*region_outside)(i) = result[i].out;
  }
  return out;
}

}  // namespace curvemesh
