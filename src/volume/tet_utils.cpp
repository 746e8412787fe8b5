// Pure helpers on linear tet meshes: signed volumes and boundary-face extraction.
#include <algorithm>
#include <array>
#include <vector>

#include "curvemesh/core/error.h"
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

struct FaceRecord {
  std::array<int, 3> key;  // sorted vertex ids
  int tet;
  int local;  // face opposite corner `local`
};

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
  std::vector<FaceRecord> faces;
  faces.reserve(4 * tets.rows());
  for (int t = 0; t < tets.rows(); ++t)
    for (int j = 0; j < 4; ++j) {
      const auto& f = kTetFaceOut[j];
      std::array<int, 3> key = {tets(t, f[0]), tets(t, f[1]), tets(t, f[2])};
      std::sort(key.begin(), key.end());
      faces.push_back({key, t, j});
    }
  std::sort(faces.begin(), faces.end(), [](const FaceRecord& a, const FaceRecord& b) {
    return a.key != b.key ? a.key < b.key : a.tet < b.tet;
  });

  struct Out {
    std::array<int, 3> tri;
    int in, out;
  };
  std::vector<Out> result;
  auto region_of = [&](int t) { return regions ? tet_region(t) : 0; };
  for (size_t i = 0; i < faces.size();) {
    size_t k = i + 1;
    while (k < faces.size() && faces[k].key == faces[i].key) ++k;
    CURVEMESH_VERIFY(k - i <= 2, Stage::volume, ExitCode::meshing,
                     "boundary_faces: face (" << faces[i].key[0] << ", " << faces[i].key[1] << ", "
                                              << faces[i].key[2] << ") is shared by " << (k - i)
                                              << " tets");
    const FaceRecord* own = &faces[i];
    int other = 0;
    bool keep = (k - i == 1);
    if (k - i == 2 && regions && region_of(faces[i].tet) != region_of(faces[i + 1].tet)) {
      keep = true;
      if (region_of(faces[i + 1].tet) < region_of(faces[i].tet)) own = &faces[i + 1];
      other = region_of(own == &faces[i] ? faces[i + 1].tet : faces[i].tet);
    }
    if (keep) {
      const auto& f = kTetFaceOut[own->local];
      result.push_back({rotate_min_first(tets(own->tet, f[0]), tets(own->tet, f[1]),
                                         tets(own->tet, f[2])),
                        region_of(own->tet), other});
    }
    i = k;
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
