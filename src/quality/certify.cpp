#include "curvemesh/quality/certify.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "curvemesh/core/error.h"
#include "core/parallel.h"

namespace curvemesh {
namespace {

struct Cell {
  SubTet sub;
  TetJacobianCoefficients n;
  double key;  // min over coefficients of s · N
};

struct Search {
  double lower, upper;  // lower ≤ min (s · det J) ≤ upper
  int splits;
};

double min_scaled(const TetJacobianCoefficients& n, double s, int count) {
  double m = std::numeric_limits<double>::infinity();
  for (int k = 0; k < count; ++k) m = std::min(m, s * n[k]);
  return m;
}

// Best-first search for min of f = s · det J over the reference tet.
// need_sign: not done before the sign of min f is decided; converge: not done before the gap is
// within tolerance · scale.
Search min_search(const TetJacobianField& g, const TetJacobianCoefficients& root, double s, bool need_sign,
                  bool converge, double scale, const CertifyOptions& options, std::vector<Cell>& heap) {
  const auto later = [](const Cell& a, const Cell& b) { return a.key > b.key; };
  heap.clear();
  heap.push_back({SubTet::Identity(), root, min_scaled(root, s, 20)});
  double upper = min_scaled(root, s, 4);  // corner coefficients are exact values
  int splits = 0;
  while (true) {
    const double lower = heap.front().key;
    const bool sign_done = !need_sign || upper <= 0 || lower > 0;
    const double gap_scale = std::max(scale, std::abs(upper));
    const bool gap_done = !converge || upper - lower <= options.tolerance * gap_scale;
    if ((sign_done && gap_done) || splits >= options.max_subdivisions) break;
    std::pop_heap(heap.begin(), heap.end(), later);
    const SubTet sub = heap.back().sub;
    heap.pop_back();
    for (const SubTet& child : subdivide(sub)) {
      const TetJacobianCoefficients n = tet_jacobian_bezier_on(g, child);
      upper = std::min(upper, min_scaled(n, s, 4));
      heap.push_back({child, n, min_scaled(n, s, 20)});
      std::push_heap(heap.begin(), heap.end(), later);
    }
    ++splits;
  }
  return {heap.front().key, upper, splits};
}

JacobianBounds bounds_with(const Tet10Nodes& control, const CertifyOptions& options, std::vector<Cell>& heap) {
  const TetJacobianField g = tet_jacobian_field(control);
  const TetJacobianCoefficients root = tet_jacobian_bezier_on(g, SubTet::Identity());
  double scale = 0;
  for (int k = 0; k < 4; ++k) scale = std::max(scale, std::abs(root[k]));
  JacobianBounds b;
  if (options.converge_bounds) {
    const Search max = min_search(g, root, -1.0, false, true, scale, options, heap);
    b.max_lower = -max.upper;
    b.max_upper = -max.lower;
    b.subdivisions += max.splits;
    scale = std::max(scale, std::abs(b.max_lower));
  } else {
    b.max_lower = -min_scaled(root, -1.0, 4);
    b.max_upper = -min_scaled(root, -1.0, 20);
  }
  const Search min = min_search(g, root, 1.0, true, options.converge_bounds, scale, options, heap);
  b.min_lower = min.lower;
  b.min_upper = min.upper;
  b.subdivisions += min.splits;
  b.status = min.upper <= 0 ? ElementStatus::invalid
             : min.lower > 0 ? ElementStatus::valid
                             : ElementStatus::undecided;
  return b;
}

}  // namespace

JacobianBounds tet_jacobian_bounds(const Tet10Nodes& control, const CertifyOptions& options) {
  std::vector<Cell> heap;
  return bounds_with(control, options, heap);
}

CertificationResult certify(const Points& nodes, const Tets10& tets, const CertifyOptions& options) {
  const Eigen::Index nt = tets.rows();
  if (nt > 0) {
    CURVEMESH_VERIFY(tets.minCoeff() >= 0 && tets.maxCoeff() < nodes.rows(), Stage::quality, ExitCode::curving,
                     "certify: node index out of range (" << tets.minCoeff() << ".." << tets.maxCoeff()
                                                          << ", " << nodes.rows() << " nodes)");
  }
  CertificationResult r;
  r.status.assign(nt, ElementStatus::undecided);
  r.min_lower.resize(nt);
  r.min_upper.resize(nt);
  r.max_lower.resize(nt);
  r.max_upper.resize(nt);
  r.straight_det.resize(nt);
  std::vector<int> splits(nt, 0);
  const int threads = detail::resolve_threads(options.threads);
  std::vector<std::vector<Cell>> heaps(threads);
  detail::parallel_for(nt, threads, [&](long begin, long end, int worker) {
    for (long t = begin; t < end; ++t) {
      const Tet10Nodes x = gather_tet(nodes, tets, static_cast<int>(t));
      const JacobianBounds b = bounds_with(tet_lagrange_to_bezier(x), options, heaps[worker]);
      r.status[t] = b.status;
      r.min_lower(t) = b.min_lower;
      r.min_upper(t) = b.min_upper;
      r.max_lower(t) = b.max_lower;
      r.max_upper(t) = b.max_upper;
      splits[t] = b.subdivisions;
      const Eigen::Vector3d e1 = (x.row(1) - x.row(0)).transpose(), e2 = (x.row(2) - x.row(0)).transpose(),
                            e3 = (x.row(3) - x.row(0)).transpose();
      r.straight_det(t) = e1.dot(e2.cross(e3));
    }
  });
  for (Eigen::Index t = 0; t < nt; ++t) {
    r.valid += r.status[t] == ElementStatus::valid;
    r.invalid += r.status[t] == ElementStatus::invalid;
    r.undecided += r.status[t] == ElementStatus::undecided;
    r.subdivisions += splits[t];
  }
  return r;
}

double scaled_jacobian(const CertificationResult& r, Eigen::Index t) {
  if (r.max_upper(t) <= 0) return -1.0;
  return std::min(1.0, r.min_lower(t) / r.max_upper(t));
}

double det_ratio(const CertificationResult& r, Eigen::Index t) {
  if (!(r.straight_det(t) > 0)) return -std::numeric_limits<double>::infinity();
  return r.min_lower(t) / r.straight_det(t);
}

}  // namespace curvemesh
