#include "curvemesh/curving/local_step.h"

#include <algorithm>
#include <array>
#include <limits>

#include "curvemesh/bezier/bezier.h"
#include "curvemesh/bezier/certified_theta.h"

namespace curvemesh {
namespace {

template <typename Elements>
NodeElements node_elements_of(const Elements& tets, int num_nodes) {
  NodeElements r;
  r.start.assign(num_nodes + 1, 0);
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    for (Eigen::Index k = 0; k < tets.cols(); ++k) ++r.start[tets(t, k) + 1];
  for (int i = 0; i < num_nodes; ++i) r.start[i + 1] += r.start[i];
  r.elements.resize(r.start[num_nodes]);
  std::vector<int> fill(r.start.begin(), r.start.end() - 1);
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    for (Eigen::Index k = 0; k < tets.cols(); ++k) r.elements[fill[tets(t, k)]++] = static_cast<int>(t);
  return r;
}

// What the pattern search maximises for one element: its certified θ while that is < 1; then
// 1 + its smallest det J coefficient at the full step over the one at x (the share of its
// current validity margin it keeps), capped at kKeptShare: without that second part the search
// stops at the first u that makes the full step valid, with an element barely valid there
// (measured on rocket_nurbs: scaled Jacobian 2e-7).
constexpr double kKeptShare = 0.5;

// At most this many moves per step size: each move raises the score, which is bounded, but a
// bound on the walk keeps the search's cost bounded whatever the geometry. (16 was too few:
// block_533f's retry then stopped converging, rocket took 8 iterations instead of 1.)
constexpr int kMaxMovesPerLevel = 100;

template <typename Cubics>
double score_of(const Cubics& cubics, double alpha) {
  const double theta = tet_certified_theta(cubics, alpha, 1.0);
  if (theta < 1.0) return theta;
  double m0 = std::numeric_limits<double>::infinity(), m1 = m0;
  for (const Cubic& c : cubics) {
    m0 = std::min(m0, c[0]);
    m1 = std::min(m1, c[0] + c[1] + c[2] + c[3]);
  }
  return 1.0 + (m0 > 0 ? std::clamp(m1 / m0, 0.0, kKeptShare) : kKeptShare);
}

template <typename Elements>
double shortest_corner_edge_of(const Elements& tets, const Points& x, const int* first, const int* last) {
  double shortest = std::numeric_limits<double>::infinity();
  for (const int* e = first; e != last; ++e)
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        shortest = std::min(shortest, (x.row(tets(*e, a)) - x.row(tets(*e, b))).norm());
  return shortest;
}

// element_score(e, u): score_of element e's coefficient cubics under displacement u.
template <typename Elements, typename Score>
LocalStepStats improve_locally(const Elements& tets, const NodeElements& around, const std::vector<char>& fixed,
                               const Points& x, const std::vector<int>& elements, const LocalStepOptions& options,
                               Points* u, const Score& element_score) {
  LocalStepStats stats;
  auto smallest_score = [&](const int* first, const int* last) {
    double m = 1.0 + kKeptShare;
    for (const int* e = first; e != last; ++e) m = std::min(m, element_score(*e, *u));
    return m;
  };
  auto smallest_theta = [&](const int* first, const int* last) {
    return std::min(1.0, smallest_score(first, last));
  };
  constexpr double kDone = 1.0 + kKeptShare;
  stats.theta_before = smallest_theta(elements.data(), elements.data() + elements.size());
  std::vector<int> nodes;
  for (int e : elements)
    for (Eigen::Index k = 0; k < tets.cols(); ++k)
      if (!fixed[tets(e, k)]) nodes.push_back(tets(e, k));
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  stats.nodes = static_cast<int>(nodes.size());
  std::vector<char> changed(x.rows(), 0);
  for (int sweep = 0; sweep < options.sweeps; ++sweep)
    for (int node : nodes) {
      const int* first = around.elements.data() + around.start[node];
      const int* last = around.elements.data() + around.start[node + 1];
      double best = smallest_score(first, last);
      if (best >= kDone) continue;
      double h = options.initial_step * shortest_corner_edge_of(tets, x, first, last);
      for (int level = 0; level <= options.halvings && best < kDone; ++level, h *= 0.5)
        for (int moves = 0, moved = 1; moved && best < kDone && moves < kMaxMovesPerLevel; ++moves) {
          moved = 0;
          const Eigen::RowVector3d start = u->row(node);
          Eigen::RowVector3d best_u = start;
          for (int d = 0; d < 3; ++d)
            for (const double sign : {-1.0, 1.0}) {
              u->row(node) = start;
              (*u)(node, d) += sign * h;
              const double value = smallest_score(first, last);
              if (value > best) {
                best = value;
                best_u = u->row(node);
                moved = 1;
              }
            }
          u->row(node) = best_u;
          if (moved) changed[node] = 1;
        }
    }
  for (int node : nodes) stats.changed += changed[node];
  stats.theta_after = smallest_theta(elements.data(), elements.data() + elements.size());
  return stats;
}

}  // namespace

NodeElements node_elements(const Tets10& tets, int num_nodes) { return node_elements_of(tets, num_nodes); }
NodeElements node_elements(const NodeIndices& tets, int num_nodes) { return node_elements_of(tets, num_nodes); }

double shortest_corner_edge(const Tets10& tets, const Points& x, const int* first, const int* last) {
  return shortest_corner_edge_of(tets, x, first, last);
}

double shortest_corner_edge(const NodeIndices& tets, const Points& x, const int* first, const int* last) {
  return shortest_corner_edge_of(tets, x, first, last);
}

LocalStepStats improve_step_locally(const Tets10& tets, const NodeElements& around, const std::vector<char>& fixed,
                                    const Points& x, const std::vector<int>& elements,
                                    const LocalStepOptions& options, Points* u) {
  return improve_locally(tets, around, fixed, x, elements, options, u, [&](int e, const Points& d) {
    return score_of(tet_coefficient_cubics(gather_tet(x, tets, e), gather_tet(d, tets, e)), options.alpha);
  });
}

LocalStepStats improve_step_locally(const TetBasis& basis, const NodeIndices& tets, const NodeElements& around,
                                    const std::vector<char>& fixed, const Points& x, const std::vector<int>& elements,
                                    const LocalStepOptions& options, Points* u) {
  return improve_locally(tets, around, fixed, x, elements, options, u, [&](int e, const Points& d) {
    return score_of(tet_coefficient_cubics(basis, gather_element(x, tets, e), gather_element(d, tets, e)),
                    options.alpha);
  });
}

}  // namespace curvemesh
