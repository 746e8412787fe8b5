#include "curvemesh/core/tet_faces.h"

#include <algorithm>

namespace curvemesh {

TetFaces match_tet_faces(const Tets& tets) {
  struct Record {
    std::array<int, 3> key;
    int tet, local;
    bool operator<(const Record& o) const { return key != o.key ? key < o.key : tet < o.tet; }
  };
  std::vector<Record> records;
  records.reserve(static_cast<size_t>(tets.rows()) * 4);
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    for (int j = 0; j < 4; ++j) {
      const auto& f = kTetFaceOut[j];
      std::array<int, 3> key = {tets(t, f[0]), tets(t, f[1]), tets(t, f[2])};
      std::sort(key.begin(), key.end());
      records.push_back({key, static_cast<int>(t), j});
    }
  std::sort(records.begin(), records.end());
  TetFaces out;
  out.faces.reserve(records.size() / 2 + 1);
  for (size_t i = 0; i < records.size();) {
    size_t k = i + 1;
    while (k < records.size() && records[k].key == records[i].key) ++k;
    if (k - i > 2) {
      out.overshared.emplace_back(records[i].key, static_cast<int>(k - i));
    } else {
      TetFace f;
      f.corners = records[i].key;
      for (size_t r = i; r < k; ++r) {
        f.tet[r - i] = records[r].tet;
        f.local[r - i] = records[r].local;
      }
      out.faces.push_back(f);
    }
    i = k;
  }
  return out;
}

}  // namespace curvemesh
