#include "curvemesh/quality/certify.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "curvemesh/core/error.h"
#include "curvemesh/core/parallel.h"

namespace curvemesh {
namespace {

// One (sub-)tet of the search: its corners in the reference tet and its coefficients.
template <class Coefficients>
struct Cell {
  SubTet sub;
  Coefficients n;
  double key;  // min over coefficients of s · N
};

struct Search {
  double lower, upper;  // lower ≤ min (s · det J) ≤ upper
  int splits;
};

// The coefficients of one element's det J, of either kind: the 20 of a P2 tet (subdivided by
// blossoming its linear Jacobian field on the child) or the order-p ones (subdivided by the
// basis's de Casteljau child maps). The 4 corner coefficients come first in both.
struct P2Coefficients {
  using Coefficients = TetJacobianCoefficients;
  const TetJacobianField& g;
  static int size(const Coefficients&) { return 20; }
  Coefficients child(const Cell<Coefficients>&, int, const SubTet& sub) const { return tet_jacobian_bezier_on(g, sub); }
};

struct OrderPCoefficients {
  using Coefficients = Eigen::VectorXd;
  const TetBasis& basis;
  static int size(const Coefficients& n) { return static_cast<int>(n.size()); }
  Coefficients child(const Cell<Coefficients>& parent, int c, const SubTet&) const { return basis.child[c] * parent.n; }
};

template <class Coefficients>
double min_scaled(const Coefficients& n, double s, int count) {
  double m = std::numeric_limits<double>::infinity();
  for (int k = 0; k < count; ++k) m = std::min(m, s * n[k]);
  return m;
}

int corner_count(int size) { return std::min(size, 4); }  // an order-1 tet has 1 coefficient

// Best-first search for min of f = s · det J over the reference tet.
// need_sign: not done before the sign of min f is decided; converge: not done before the gap is
// within tolerance · scale.
template <class Kind>
Search min_search(const Kind& kind, const typename Kind::Coefficients& root, double s, bool need_sign, bool converge,
                  double scale, const CertifyOptions& options, std::vector<Cell<typename Kind::Coefficients>>& heap) {
  using C = Cell<typename Kind::Coefficients>;
  const auto later = [](const C& a, const C& b) { return a.key > b.key; };
  const int count = Kind::size(root), corners = corner_count(count);
  heap.clear();
  heap.push_back({SubTet::Identity(), root, min_scaled(root, s, count)});
  double upper = min_scaled(root, s, corners);  // corner coefficients are exact values
  int splits = 0;
  while (true) {
    const double lower = heap.front().key;
    const bool sign_done = !need_sign || upper <= 0 || lower > 0;
    const double gap_scale = std::max(scale, std::abs(upper));
    const bool gap_done = !converge || upper - lower <= options.tolerance * gap_scale;
    if ((sign_done && gap_done) || splits >= options.max_subdivisions) break;
    std::pop_heap(heap.begin(), heap.end(), later);
    const C parent = std::move(heap.back());
    heap.pop_back();
    const std::array<SubTet, 8> children = subdivide(parent.sub);
    for (int c = 0; c < 8; ++c) {
      typename Kind::Coefficients n = kind.child(parent, c, children[c]);
      upper = std::min(upper, min_scaled(n, s, corners));
      const double key = min_scaled(n, s, count);
      heap.push_back({children[c], std::move(n), key});
      std::push_heap(heap.begin(), heap.end(), later);
    }
    ++splits;
  }
  return {heap.front().key, upper, splits};
}

template <class Kind>
JacobianBounds bounds_with(const Kind& kind, const typename Kind::Coefficients& root, const CertifyOptions& options,
                           std::vector<Cell<typename Kind::Coefficients>>& heap) {
  const int corners = corner_count(Kind::size(root));
  double scale = 0;
  for (int k = 0; k < corners; ++k) scale = std::max(scale, std::abs(root[k]));
  JacobianBounds b;
  if (options.converge_bounds) {
    const Search max = min_search(kind, root, -1.0, false, true, scale, options, heap);
    b.max_lower = -max.upper;
    b.max_upper = -max.lower;
    b.subdivisions += max.splits;
    scale = std::max(scale, std::abs(b.max_lower));
  } else {
    b.max_lower = -min_scaled(root, -1.0, corners);
    b.max_upper = -min_scaled(root, -1.0, Kind::size(root));
  }
  const Search min = min_search(kind, root, 1.0, true, options.converge_bounds, scale, options, heap);
  b.min_lower = min.lower;
  b.min_upper = min.upper;
  b.subdivisions += min.splits;
  b.status = min.upper <= 0 ? ElementStatus::invalid
             : min.lower > 0 ? ElementStatus::valid
                             : ElementStatus::undecided;
  return b;
}

JacobianBounds p2_bounds(const Tet10Nodes& control, const CertifyOptions& options,
                         std::vector<Cell<TetJacobianCoefficients>>& heap) {
  const TetJacobianField g = tet_jacobian_field(control);
  const P2Coefficients kind{g};
  return bounds_with(kind, tet_jacobian_bezier_on(g, SubTet::Identity()), options, heap);
}

JacobianBounds order_p_bounds(const TetBasis& basis, const ElementPoints& control, const CertifyOptions& options,
                              std::vector<Cell<Eigen::VectorXd>>& heap) {
  const OrderPCoefficients kind{basis};
  return bounds_with(kind, tet_jacobian_coefficients(basis, control), options, heap);
}

// Certifies every row of `tets` (first 4 columns: the corners) with `bounds(t, heap)`.
template <class Coefficients, class Tets, class Bounds>
CertificationResult certify_each(const Points& nodes, const Tets& tets, const CertifyOptions& options,
                                 const Bounds& bounds) {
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
  parallel_for(nt, options.threads, [&](long long begin, long long end) {
    std::vector<Cell<Coefficients>> heap;  // subdivision scratch, reused over the chunk
    for (long long t = begin; t < end; ++t) {
      check_deadline(options.deadline, Stage::quality, "certification");
      const JacobianBounds b = bounds(static_cast<Eigen::Index>(t), heap);
      r.status[t] = b.status;
      r.min_lower(t) = b.min_lower;
      r.min_upper(t) = b.min_upper;
      r.max_lower(t) = b.max_lower;
      r.max_upper(t) = b.max_upper;
      splits[t] = b.subdivisions;
      const auto corner = [&](int i) { return nodes.row(tets(t, i)).transpose(); };
      const Eigen::Vector3d e1 = corner(1) - corner(0), e2 = corner(2) - corner(0), e3 = corner(3) - corner(0);
      r.straight_det(t) = e1.dot(e2.cross(e3));
    }
  }, 64);
  for (Eigen::Index t = 0; t < nt; ++t) {
    r.valid += r.status[t] == ElementStatus::valid;
    r.invalid += r.status[t] == ElementStatus::invalid;
    r.undecided += r.status[t] == ElementStatus::undecided;
    r.subdivisions += splits[t];
  }
  return r;
}

}  // namespace

JacobianBounds tet_jacobian_bounds(const Tet10Nodes& control, const CertifyOptions& options) {
  std::vector<Cell<TetJacobianCoefficients>> heap;
  return p2_bounds(control, options, heap);
}

JacobianBounds tet_jacobian_bounds(const TetBasis& basis, const ElementPoints& control, const CertifyOptions& options) {
  std::vector<Cell<Eigen::VectorXd>> heap;
  return order_p_bounds(basis, control, options, heap);
}

CertificationResult certify(const Points& nodes, const Tets10& tets, const CertifyOptions& options) {
  return certify_each<TetJacobianCoefficients>(nodes, tets, options, [&](Eigen::Index t, auto& heap) {
    return p2_bounds(tet_lagrange_to_bezier(gather_tet(nodes, tets, static_cast<int>(t))), options, heap);
  });
}

CertificationResult certify(const Points& nodes, const ElementIndices& tets, const TetBasis& basis,
                            const CertifyOptions& options) {
  CURVEMESH_VERIFY(tets.cols() == tet_node_count(basis.order), Stage::quality, ExitCode::usage,
                   "certify: " << tets.cols() << " nodes per tet for order " << basis.order << " (expected "
                               << tet_node_count(basis.order) << ")");
  if (basis.order == 2) {
    const Tets10 tets10 = tets;
    return certify(nodes, tets10, options);
  }
  return certify_each<Eigen::VectorXd>(nodes, tets, options, [&](Eigen::Index t, auto& heap) {
    return order_p_bounds(basis, to_bezier(basis.conversion, gather_element(nodes, tets, t)), options, heap);
  });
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
