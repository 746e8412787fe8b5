#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "curvemesh/core/error.h"
#include "curvemesh/curving/targets.h"
#include "curvemesh/bezier/bezier.h"
#include "curving/cad_params.h"
#include "curvemesh/core/parallel.h"

namespace curvemesh {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// Target row of each edge of each boundary triangle (-1: no target, the edge stays straight), in
// the triangle's node order 3=(0,1) 4=(1,2) 5=(2,0).
Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> triangle_targets(const TetMesh& mesh,
                                                                       const BoundaryTargets& targets) {
  std::map<std::pair<int, int>, int> row;
  for (Eigen::Index b = 0; b < targets.edges.rows(); ++b) {
    const int i = targets.edges(b, 0), j = targets.edges(b, 1);
    row.emplace(std::minmax(i, j), static_cast<int>(b));
  }
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> out(mesh.boundary_triangles.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto it = row.find(std::minmax(mesh.boundary_triangles(f, kTriEdge[k][0]),
                                           mesh.boundary_triangles(f, kTriEdge[k][1])));
      out(f, k) = it == row.end() ? -1 : it->second;
    }
  return out;
}

// Smallest Bézier coefficient of the Jacobian of curved boundary triangle f (against its straight
// unit normal) over the straight triangle's value (twice its area); +inf for a degenerate straight one.
double jacobian_ratio(const TetMesh& mesh, const Points& midpoints,
                      const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& tri_targets, Eigen::Index f) {
  Tri6Nodes nodes;
  for (int k = 0; k < 3; ++k) nodes.row(k) = mesh.vertices.row(mesh.boundary_triangles(f, k));
  for (int k = 0; k < 3; ++k) {
    const int b = tri_targets(f, k);
    nodes.row(3 + k) = b >= 0 ? Eigen::RowVector3d(midpoints.row(b))
                              : Eigen::RowVector3d(0.5 * (nodes.row(kTriEdge[k][0]) + nodes.row(kTriEdge[k][1])));
  }
  const Vector3d a = nodes.row(0).transpose(), e1 = nodes.row(1).transpose() - a, e2 = nodes.row(2).transpose() - a;
  const double straight = e1.cross(e2).norm();
  if (!(straight > 0)) return std::numeric_limits<double>::infinity();
  const TriJacobianCoefficients c = tri_jacobian_bezier(nodes, tri_straight_normal(nodes));
  return *std::min_element(c.begin(), c.end()) / straight;
}

// Where the mid-node of target row b may go: a point of its CAD entity for each search
// coordinate (s, r) (s along the edge as a fraction of its length, r across it, 0 for a curve).
class TargetSpace {
 public:
  TargetSpace(const TetMesh& mesh, const CadModel& model, const BoundaryTargets& targets, int b)
      : model_(model), dim_(targets.dim(b)), entity_(targets.entity(b)) {
    const int i = targets.edges(b, 0), j = targets.edges(b, 1);
    const Vector3d xa = mesh.vertices.row(i).transpose(), xb = mesh.vertices.row(j).transpose();
    mid_ = 0.5 * (xa + xb);
    length_ = (xb - xa).norm();
    const Vector3d start = targets.midpoints.row(b).transpose();
    if (dim_ == 1) {
      span_ = detail::curve_span(mesh, model, entity_, i, j);
      double guess = span_.at(0.5);
      const double t = project_to_edge(model, entity_, start, &guess).t;
      // Fraction of the span of the current target (unwrapped on a closed curve).
      double dt = t - span_.ta;
      const double period = span_.range(1) - span_.range(0);
      if (span_.closed && std::abs(span_.tb - span_.ta) > 0 && dt * (span_.tb - span_.ta) < 0) dt += period;
      s0_ = std::abs(span_.tb - span_.ta) > 0 ? dt / (span_.tb - span_.ta) : 0.5;
      return;
    }
    Vector2d ua, ub;
    detail::edge_uvs(mesh, model, entity_, i, j, &ua, &ub);
    const Vector2d guess = 0.5 * (ua + ub);
    uv0_ = project_to_face(model, entity_, start, &guess).uv;
    // uv directions whose images are the edge direction and the in-surface normal to it (first-order).
    const double h = 1e-6 * std::max((ub - ua).norm(), 1e-12);
    const Vector3d p0 = face_point(model, entity_, uv0_);
    Eigen::Matrix<double, 3, 2> d;
    d.col(0) = (face_point(model, entity_, uv0_ + Vector2d(h, 0)) - p0) / h;
    d.col(1) = (face_point(model, entity_, uv0_ + Vector2d(0, h)) - p0) / h;
    const Vector3d n = d.col(0).cross(d.col(1));
    if (!(n.norm() > 0)) return;  // singular point: no sliding here
    const Vector3d along = xb - xa, across = n.normalized().cross(along);
    const Eigen::Matrix2d gram = d.transpose() * d;
    along_ = gram.ldlt().solve(d.transpose() * along);
    across_ = gram.ldlt().solve(d.transpose() * across);
    usable_ = along_.allFinite() && across_.allFinite();
  }

  bool usable() const { return usable_; }
  int dim() const { return dim_; }
  /// Search coordinate of the current target: (fraction along, 0) for a curve, (0, 0) on a face.
  Vector2d origin() const { return dim_ == 1 ? Vector2d(s0_, 0) : Vector2d(0, 0); }
  /// The CAD point at search coordinate q; false where it leaves the jump limit or the evaluation fails.
  bool point(const Vector2d& q, double jump, Vector3d* p) const {
    try {
      if (dim_ == 1) {
        *p = edge_point(model_, entity_, span_.at(q(0)));
      } else {
        const Vector2d uv = uv0_ + q(0) * along_ + q(1) * across_;
        if (!uv_on_face(model_, entity_, uv)) return false;  // on the surface but outside the trimmed face
        *p = face_point(model_, entity_, uv);
      }
    } catch (const Error&) {
      return false;
    }
    return p->allFinite() && (*p - mid_).norm() <= jump * length_;
  }

 private:
  const CadModel& model_;
  int dim_, entity_;
  Vector3d mid_;
  double length_ = 0;
  detail::CurveSpan span_;
  double s0_ = 0.5;
  Vector2d uv0_ = Vector2d::Zero(), along_ = Vector2d::Zero(), across_ = Vector2d::Zero();
  bool usable_ = true;
};

}  // namespace

std::vector<double> boundary_triangle_jacobian_ratios(const TetMesh& mesh, const BoundaryTargets& targets) {
  const auto tri_targets = triangle_targets(mesh, targets);
  std::vector<double> out(mesh.boundary_triangles.rows());
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
    out[f] = jacobian_ratio(mesh, targets.midpoints, tri_targets, f);
  return out;
}

SlideStats slide_folding_targets(const TetMesh& mesh, const CadModel& model, const SlideOptions& options,
                                 BoundaryTargets* targets) {
  SlideStats stats;
  const auto tri_targets = triangle_targets(mesh, *targets);
  const Eigen::Index num_tris = mesh.boundary_triangles.rows();
  std::vector<double> ratio(num_tris);
  parallel_for(num_tris, options.threads, [&](long long lo, long long hi) {
    for (long long f = lo; f < hi; ++f) ratio[f] = jacobian_ratio(mesh, targets->midpoints, tri_targets, f);
  });
  std::vector<std::vector<int>> target_tris(targets->edges.rows());
  for (Eigen::Index f = 0; f < num_tris; ++f)
    for (int k = 0; k < 3; ++k)
      if (tri_targets(f, k) >= 0) target_tris[tri_targets(f, k)].push_back(static_cast<int>(f));
  auto at_most = [&](double level) {
    std::vector<int> out;
    for (Eigen::Index f = 0; f < num_tris; ++f)
      if (ratio[f] <= level) out.push_back(static_cast<int>(f));
    return out;
  };
  const double below = std::max(options.below, 0.0);
  std::vector<int> todo = at_most(below);
  stats.folded_before = static_cast<int>(at_most(0).size());
  stats.thin_before = static_cast<int>(todo.size()) - stats.folded_before;
  if (todo.empty()) return stats;

  const Points parametric = targets->midpoints;
  std::vector<char> slid(targets->edges.rows(), 0);
  // Worst ratio over the triangles of target b with its mid-node at p.
  auto worst_with = [&](int b, const Vector3d& p) {
    const Eigen::RowVector3d keep = targets->midpoints.row(b);
    targets->midpoints.row(b) = p.transpose();
    double worst = std::numeric_limits<double>::infinity();
    for (int f : target_tris[b]) worst = std::min(worst, jacobian_ratio(mesh, targets->midpoints, tri_targets, f));
    targets->midpoints.row(b) = keep;
    return worst;
  };
  for (int pass = 0; pass < options.passes && !todo.empty(); ++pass) {
    std::vector<int> rows;
    for (int f : todo)
      for (int k = 0; k < 3; ++k)
        if (tri_targets(f, k) >= 0) rows.push_back(tri_targets(f, k));
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    for (int b : rows) {
      const TargetSpace space(mesh, model, *targets, b);
      if (!space.usable()) continue;
      const Vector3d parametric_b = parametric.row(b).transpose();
      // Score: the worst ratio up to the goal, then the distance to the parametric target.
      auto better = [&](double worst, const Vector3d& p, double best_worst, const Vector3d& best_p) {
        const double a = std::min(worst, options.goal), c = std::min(best_worst, options.goal);
        if (a != c) return a > c;
        return (p - parametric_b).norm() < (best_p - parametric_b).norm();
      };
      Vector3d best_p = targets->midpoints.row(b).transpose();
      double best_worst = worst_with(b, best_p);
      if (best_worst >= options.goal) continue;
      Vector2d best_q = space.origin();
      // Coarse grid around the parametric position, then a finer one around the best point.
      const Vector2d center = space.origin();
      const double along = space.dim() == 1 ? 0.25 : 0.2, across = space.dim() == 1 ? 0 : 0.3;
      for (int level = 0; level < 3; ++level) {
        const double step = 0.05 / std::pow(4.0, level);
        const Vector2d c = level == 0 ? center : best_q;
        const int ns = level == 0 ? static_cast<int>(std::round(along / step)) : 4;
        const int nr = across > 0 ? (level == 0 ? static_cast<int>(std::round(across / step)) : 4) : 0;
        for (int i = -ns; i <= ns; ++i)
          for (int j = -nr; j <= nr; ++j) {
            const Vector2d q = c + Vector2d(i * step, j * step);
            if (space.dim() == 1 ? std::abs(q(0) - 0.5) > 0.25 : std::abs(q(0)) > along || std::abs(q(1)) > across)
              continue;
            Vector3d p;
            if (!space.point(q, options.jump_factor, &p)) continue;
            const double worst = worst_with(b, p);
            if (better(worst, p, best_worst, best_p)) {
              best_worst = worst;
              best_p = p;
              best_q = q;
            }
          }
      }
      if ((best_p - targets->midpoints.row(b).transpose()).norm() > 0) {
        targets->midpoints.row(b) = best_p.transpose();
        slid[b] = 1;
        for (int f : target_tris[b]) ratio[f] = jacobian_ratio(mesh, targets->midpoints, tri_targets, f);
      }
    }
    todo = at_most(below);
  }
  // A triangle that still folds gets its parametric mid-nodes back (the curving then curves those
  // edges partway rather than exactly on a slid but folded corner); that may fold a neighbour slid
  // jointly with it, so until no folded triangle has a slid mid-node.
  std::vector<int> folds = at_most(0);
  for (bool again = true; again;) {
    again = false;
    for (int f : folds)
      for (int k = 0; k < 3; ++k) {
        const int b = tri_targets(f, k);
        if (b < 0 || !slid[b]) continue;
        targets->midpoints.row(b) = parametric.row(b);
        slid[b] = 0;
        again = true;
        for (int g : target_tris[b]) ratio[g] = jacobian_ratio(mesh, targets->midpoints, tri_targets, g);
      }
    folds = at_most(0);
  }
  stats.slid = static_cast<int>(std::count(slid.begin(), slid.end(), 1));
  stats.folded_after = static_cast<int>(folds.size());
  std::vector<int> slid_rows;
  for (Eigen::Index b = 0; b < targets->edges.rows(); ++b)
    if (slid[b]) slid_rows.push_back(static_cast<int>(b));
  if (!slid_rows.empty()) compute_target_parameters(mesh, model, slid_rows, options.threads, targets);
  return stats;
}

}  // namespace curvemesh
