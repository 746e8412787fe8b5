// Thin-face size caps: narrow faces (thread flanks, plate sides, blade tips) need boundary
// nodes spaced like their width, or every triangle across them is a sliver.
#include <algorithm>
#include <cmath>
#include <limits>

#include "surface/surface_internal.h"

namespace curvemesh::surface_detail {
namespace {

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        Eigen::Vector3d& foot) {
  const Eigen::Vector3d ab = b - a;
  const double s = std::clamp(ab.dot(p - a) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
  foot = a + s * ab;
  return (foot - p).norm();
}

}  // namespace

EdgeCaps thin_face_caps(const OcctModel& m, const std::vector<EdgeMesh>& edges, const GlobalVertices& g,
                        const SizeParams& p) {
  const size_t ne = edges.size();
  std::vector<Eigen::AlignedBox3d> box(ne);
  for (size_t e = 0; e < ne; ++e)
    for (int v : edges[e].global) box[e].extend(g.x[v]);
  std::vector<std::vector<double>> cap(ne);
  for (size_t e = 0; e < ne; ++e) cap[e].assign(edges[e].t.size(), std::numeric_limits<double>::infinity());
  constexpr double kFacing = 0.5;  // |cos| of the angle to both tangents must stay below this

  for (const OcctFaceData& fd : m.face_data) {
    std::vector<int> fe(fd.edges.begin(), fd.edges.end());
    std::sort(fe.begin(), fe.end());
    fe.erase(std::unique(fe.begin(), fe.end()), fe.end());
    for (int e : fe) {
      const EdgeMesh& em = edges[e - 1];
      if (em.degenerated) continue;
      const int n = int(em.global.size());
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d& x = g.x[em.global[k]];
        const Eigen::Vector3d tan = g.x[em.global[std::min(k + 1, n - 1)]] - g.x[em.global[std::max(k - 1, 0)]];
        double best = cap[e - 1][k];
        for (int o : fe) {
          if (o == e || edges[o - 1].degenerated) continue;
          if (box[o - 1].exteriorDistance(x) >= best / 1.5) continue;
          const EdgeMesh& om = edges[o - 1];
          for (size_t j = 1; j < om.global.size(); ++j) {
            if (om.global[j - 1] == em.global[k] || om.global[j] == em.global[k]) continue;  // a corner
            const Eigen::Vector3d &a = g.x[om.global[j - 1]], &b = g.x[om.global[j]];
            Eigen::Vector3d foot;
            const double d = segment_distance(x, a, b, foot);
            if (!(d > 1e-6 * tan.norm()) || 1.5 * d >= best) continue;
            const Eigen::Vector3d r = foot - x;
            if (std::abs(r.dot(tan)) > kFacing * d * tan.norm()) continue;
            if (std::abs(r.dot(b - a)) > kFacing * d * (b - a).norm()) continue;
            best = 1.5 * d;
          }
        }
        cap[e - 1][k] = best;
      }
    }
  }

  // Every capped edge is listed (the caps replace those of an earlier pass); none when no node
  // is still much coarser than its cap.
  EdgeCaps out(ne);
  bool needed = false;
  for (size_t e = 0; e < ne; ++e) {
    const EdgeMesh& em = edges[e];
    bool capped = false;
    for (size_t k = 0; k < em.t.size(); ++k) {
      const double c = std::max(cap[e][k], p.min_size);
      needed |= c < 0.8 * em.h[k];
      capped |= c < p.size;
    }
    if (capped)
      for (size_t k = 0; k < em.t.size(); ++k) out[e].push_back({em.t[k], std::clamp(cap[e][k], p.min_size, p.size)});
  }
  return needed ? out : EdgeCaps{};
}

}  // namespace curvemesh::surface_detail
