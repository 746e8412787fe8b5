#include "optimize/node_ascent.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "curvemesh/bezier/bezier.h"

namespace curvemesh {
namespace detail {
namespace {

using Coefficients = Eigen::VectorXd;
constexpr double kMaxTie = 1e-9;

// Min-norm point of the convex hull of `g` (Gilbert's algorithm; the hull is small).
Eigen::Vector3d min_norm_point(const std::vector<Eigen::Vector3d>& g) {
  Eigen::Vector3d d = g[0];
  for (const Eigen::Vector3d& v : g)
    if (v.squaredNorm() < d.squaredNorm()) d = v;
  for (int iteration = 0; iteration < 200; ++iteration) {
    std::size_t i = 0;
    double lowest = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < g.size(); ++k) {
      const double value = g[k].dot(d);
      if (value < lowest) lowest = value, i = k;
    }
    const double dd = d.squaredNorm();
    if (lowest >= dd - 1e-12 * std::max(dd, 1e-300)) break;
    const Eigen::Vector3d step = g[i] - d;
    const double lambda = std::clamp(-d.dot(step) / step.squaredNorm(), 0.0, 1.0);
    if (lambda <= 0) break;
    d += lambda * step;
  }
  return d;
}

}  // namespace

void move_node(const ElementOrder& order, int local, const Eigen::RowVector3d& step, ElementPoints* lagrange) {
  lagrange->row(local) += step;
  if (local >= 4) return;
  for (int k = 4; k < order.nodes; ++k)
    if (order.carry[k][local] > 0) lagrange->row(k) += order.carry[k][local] * step;
}

AffineCoefficients affine_coefficients(const ElementOrder& order, const ElementPoints& nodes, int local,
                                       const Eigen::Matrix3d* reference_inverse) {
  AffineCoefficients form;
  if (order.order >= 3 && reference_inverse == nullptr) {
    // The move's control-point shares: a corner's own control point alone (it carries the
    // others), else V^-1's column of the node.
    Eigen::VectorXd shares = local < 4 ? Eigen::VectorXd(Eigen::VectorXd::Unit(order.nodes, local))
                                       : Eigen::VectorXd(order.basis->conversion.to_bezier.col(local));
    form.base = tet_jacobian_coefficients(*order.basis, to_bezier(order.basis->conversion, nodes), shares, &form.slope);
    return form;
  }
  ElementPoints lagrange = nodes;
  form.base = element_coefficients(order, lagrange);
  form.relative = reference_inverse != nullptr;
  if (form.relative) form.stretch = corner_stretches(Tet10Nodes(lagrange), *reference_inverse);
  // The coefficients are affine in the move, so one finite step per axis is exact up to rounding;
  // a step of the element's size keeps the rounding relative to the coefficients themselves.
  double size = 0;
  for (int k = 0; k < 6; ++k)
    size = std::max(size, (lagrange.row(kTetEdge[k][0]) - lagrange.row(kTetEdge[k][1])).norm());
  form.slope.resize(form.base.size(), 3);
  for (int d = 0; d < 3; ++d) {
    lagrange = nodes;
    Eigen::RowVector3d step = Eigen::RowVector3d::Zero();
    step(d) = size;
    move_node(order, local, step, &lagrange);
    form.slope.col(d) = (element_coefficients(order, lagrange) - form.base) / size;
    if (form.relative) {
      const CornerStretches moved = corner_stretches(Tet10Nodes(lagrange), *reference_inverse);
      for (int i = 0; i < 4; ++i) form.stretch_slope[d][i] = (moved[i] - form.stretch[i]) / size;
    }
  }
  return form;
}

namespace {

CornerStretches stretches_at(const AffineCoefficients& e, const Eigen::Vector3d& dx) {
  CornerStretches f = e.stretch;
  for (int i = 0; i < 4; ++i)
    for (int d = 0; d < 3; ++d) f[i] += dx(d) * e.stretch_slope[d][i];
  return f;
}

}  // namespace

bool keeps_stretch(const std::vector<AffineCoefficients>& elements, const Eigen::Vector3d& origin,
                   const Eigen::Vector3d& x) {
  const Eigen::Vector3d dx = x - origin;
  for (const AffineCoefficients& e : elements)
    if (e.relative && !(stretch_quality(stretches_at(e, dx)) >= e.stretch_floor)) return false;
  return true;
}

double coefficient_quality(const Coefficients& n) {
  const double lo = n.minCoeff(), hi = n.maxCoeff();
  if (lo <= 0 || hi <= 0) return std::min(lo, 0.0);
  return lo / hi;
}

double worst_quality(const std::vector<AffineCoefficients>& elements, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& x) {
  const Eigen::Vector3d dx = x - origin;
  double worst = std::numeric_limits<double>::infinity();
  for (const AffineCoefficients& e : elements)
    worst = std::min(worst, coefficient_quality(e.base + e.slope * dx));
  return worst;
}

Eigen::Vector3d ascent_direction(const std::vector<AffineCoefficients>& elements, const Eigen::Vector3d& origin,
                                 const Eigen::Vector3d& x, const Eigen::MatrixXd& tangent, double active_gap,
                                 double* predicted) {
  const Eigen::Vector3d dx = x - origin;
  const Eigen::Matrix3d project = tangent * tangent.transpose();  // onto the directions the node can move in
  // Each element's quality is min_k N_k / max_j N_j. Several j can attain the max (a straight
  // part of the element has equal coefficients), so every pair (k, j) with j tied at the max is a
  // ratio of its own: raising N_k / N_j for one j alone would raise another N_j. (Near-ties are
  // left to the line search: ascending them too was measured worse on impeller and crankshaft.)
  std::vector<Coefficients> values;
  values.reserve(elements.size());
  std::vector<std::array<StretchTerm, 8>> stretch(elements.size());
  double worst = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < elements.size(); ++i) {
    const AffineCoefficients& e = elements[i];
    values.push_back(e.base + e.slope * dx);
    const double hi = values.back().maxCoeff();
    if (hi > 0) worst = std::min(worst, values.back().minCoeff() / hi);
    if (e.relative) stretch[i] = stretch_terms(stretches_at(e, dx));
  }
  // Calls f(i, j, k) for every ratio N_k / N_j of element i, j tied at its element's max.
  auto for_each_ratio = [&](auto&& f) {
    for (std::size_t i = 0; i < elements.size(); ++i) {
      const double hi = values[i].maxCoeff();
      if (hi <= 0) continue;
      const Eigen::Index n = values[i].size();
      for (Eigen::Index j = 0; j < n; ++j)
        if (values[i](j) >= hi * (1 - kMaxTie))
          for (Eigen::Index k = 0; k < n; ++k) f(i, j, k);
    }
  };
  const double active_below = worst * (1 + active_gap);
  std::vector<Eigen::Vector3d> active;
  for_each_ratio([&](std::size_t i, Eigen::Index j, Eigen::Index k) {
    const Coefficients& n = values[i];
    if (n(k) / n(j) > active_below) return;
    const Eigen::Matrix<double, Eigen::Dynamic, 3>& slope = elements[i].slope;
    active.push_back(project * ((slope.row(k).transpose() * n(j) - n(k) * slope.row(j).transpose()) / (n(j) * n(j))));
  });
  // Stretch terms near their floor join the hull, so that d raises them too (it leads away from
  // the floor instead of into it). A term's rate along axis d: <d value / dF, dF / dx_d>.
  for (std::size_t i = 0; i < elements.size(); ++i) {
    if (!elements[i].relative) continue;
    for (const StretchTerm& term : stretch[i]) {
      if (term.value > elements[i].stretch_floor * (1 + active_gap)) continue;
      Eigen::Vector3d g;
      for (int d = 0; d < 3; ++d) g(d) = (term.gradient.array() * elements[i].stretch_slope[d][term.corner].array()).sum();
      active.push_back(project * g);
    }
  }
  *predicted = std::numeric_limits<double>::infinity();
  if (active.empty()) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d d = min_norm_point(active);
  const double rate = d.squaredNorm();  // every active ratio grows at least this fast along d
  if (rate <= 0) return d;
  // Along d each ratio changes at (s_k N_j - N_k s_j) / N_j^2, s = slope d.
  std::vector<Coefficients> along;
  along.reserve(elements.size());
  for (const AffineCoefficients& e : elements) along.push_back(e.slope * d);
  for_each_ratio([&](std::size_t i, Eigen::Index j, Eigen::Index k) {
    const Coefficients& n = values[i];
    const double value = n(k) / n(j);
    if (value <= active_below) return;
    const double closing = rate - (along[i](k) * n(j) - n(k) * along[i](j)) / (n(j) * n(j));
    if (closing > 0) *predicted = std::min(*predicted, (value - worst) / closing);
  });
  return d;
}

}  // namespace detail
}  // namespace curvemesh
