#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "curvemesh/core/error.h"
#include "curvemesh/curving/order_p_nodes.h"
#include "curvemesh/curving/targets.h"
#include "curvemesh/bezier/bezier.h"
#include "curvemesh/bezier/order_p.h"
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

// Where a sliding node sits: the CAD entity it slides on, and the mesh edge (a, b) whose curve span
// (dim 1) or direction (dim 2) its search coordinates follow.
struct SlotFrame {
  int dim = 0, entity = 0;
  int a = 0, b = 0;
  Vector3d mid = Vector3d::Zero();  // the node's straight position: the centre of the jump limit
  double centre = 0.5;              // dim 1: the node's lattice fraction of the span (k / p)
  double scale = 1;                 // search extent and steps over P2's (2 / p: the node spacing)
  bool has_param = false;           // param: the current target's t or (u, v) (else projected)
  Vector2d param = Vector2d::Zero();
};

// Where the node of a SlotFrame may go: a point of its CAD entity for each search coordinate
// (s, r) (s along edge (a, b) as a fraction of its length, r across it, 0 for a curve). The edge's
// length is also the unit of the jump limit.
class TargetSpace {
 public:
  TargetSpace(const TetMesh& mesh, const CadModel& model, const SlotFrame& frame, const Vector3d& start)
      : model_(model), frame_(frame) {
    const Vector3d xa = mesh.vertices.row(frame.a).transpose(), xb = mesh.vertices.row(frame.b).transpose();
    length_ = (xb - xa).norm();
    if (frame.dim == 1) {
      span_ = detail::curve_span(mesh, model, frame.entity, frame.a, frame.b);
      double t = frame.param(0);
      if (!frame.has_param) {
        double guess = span_.at(0.5);
        t = project_to_edge(model, frame.entity, start, &guess).t;
      }
      // Fraction of the span of the current target (unwrapped on a closed curve).
      double dt = t - span_.ta;
      const double period = span_.range(1) - span_.range(0);
      if (span_.closed && std::abs(span_.tb - span_.ta) > 0 && dt * (span_.tb - span_.ta) < 0) dt += period;
      s0_ = std::abs(span_.tb - span_.ta) > 0 ? dt / (span_.tb - span_.ta) : 0.5;
      return;
    }
    Vector2d ua, ub;
    detail::edge_uvs(mesh, model, frame.entity, frame.a, frame.b, &ua, &ub);
    const Vector2d guess = 0.5 * (ua + ub);
    uv0_ = frame.has_param ? frame.param : project_to_face(model, frame.entity, start, &guess).uv;
    // uv directions whose images are the edge direction and the in-surface normal to it (first-order).
    const double h = 1e-6 * std::max((ub - ua).norm(), 1e-12);
    const Vector3d p0 = face_point(model, frame.entity, uv0_);
    Eigen::Matrix<double, 3, 2> d;
    d.col(0) = (face_point(model, frame.entity, uv0_ + Vector2d(h, 0)) - p0) / h;
    d.col(1) = (face_point(model, frame.entity, uv0_ + Vector2d(0, h)) - p0) / h;
    const Vector3d n = d.col(0).cross(d.col(1));
    if (!(n.norm() > 0)) return;  // singular point: every search point is the target's projection
    const Vector3d along = xb - xa, across = n.normalized().cross(along);
    const Eigen::Matrix2d gram = d.transpose() * d;
    along_ = gram.ldlt().solve(d.transpose() * along);
    across_ = gram.ldlt().solve(d.transpose() * across);
    usable_ = along_.allFinite() && across_.allFinite();
  }

  bool usable() const { return usable_; }
  int dim() const { return frame_.dim; }
  /// Search coordinate of the current target: (fraction along, 0) for a curve, (0, 0) on a face.
  Vector2d origin() const { return frame_.dim == 1 ? Vector2d(s0_, 0) : Vector2d(0, 0); }
  /// The coarse search's step unit (P2's 1), and its extent along and across (0 on a curve).
  double scale() const { return frame_.scale; }
  double along() const { return (frame_.dim == 1 ? 0.25 : 0.2) * frame_.scale; }
  double across() const { return (frame_.dim == 1 ? 0 : 0.3) * frame_.scale; }
  /// Whether q is inside the search region: the middle of the node's span on a curve, the box
  /// along x across around the target on a face.
  bool inside(const Vector2d& q) const {
    return frame_.dim == 1 ? !(std::abs(q(0) - frame_.centre) > along())
                           : !(std::abs(q(0)) > along() || std::abs(q(1)) > across());
  }
  /// The CAD point (and its t or (u, v)) at search coordinate q; false where it leaves the jump
  /// limit or the evaluation fails.
  bool point(const Vector2d& q, double jump, Vector3d* p, Vector2d* param) const {
    try {
      if (frame_.dim == 1) {
        const double t = span_.at(q(0));
        *p = edge_point(model_, frame_.entity, t);
        *param = Vector2d(t, 0);
      } else {
        const Vector2d uv = uv0_ + q(0) * along_ + q(1) * across_;
        if (!uv_on_face(model_, frame_.entity, uv)) return false;  // on the surface but outside the trimmed face
        *p = face_point(model_, frame_.entity, uv);
        *param = uv;
      }
    } catch (const Error&) {
      return false;
    }
    return p->allFinite() && (*p - frame_.mid).norm() <= jump * length_;
  }

 private:
  const CadModel& model_;
  SlotFrame frame_;
  double length_ = 0;
  detail::CurveSpan span_;
  double s0_ = 0.5;
  Vector2d uv0_ = Vector2d::Zero(), along_ = Vector2d::Zero(), across_ = Vector2d::Zero();
  bool usable_ = true;
};

using SlotTable = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The sliding itself, for any order: `slots` (#F by the non-corner nodes of a triangle, -1 where a
// node has no target) index rows of `positions` (the targets) and of `frames`; ratio(f) is the
// Jacobian ratio of boundary triangle f with its nodes at `positions`. See slide_folding_targets.
// `slid` (one per row) and `params` (the slid rows' t or (u, v)) are outputs.
template <typename Ratio>
SlideStats slide_slots(const TetMesh& mesh, const CadModel& model, const SlideOptions& options, const SlotTable& slots,
                       const std::vector<SlotFrame>& frames, Ratio ratio_of, Points* positions, std::vector<char>* slid,
                       std::vector<Vector2d>* params) {
  SlideStats stats;
  const Eigen::Index num_tris = slots.rows();
  const Eigen::Index num_rows = positions->rows();
  std::vector<double> ratio(num_tris);
  parallel_for(num_tris, options.threads, [&](long long lo, long long hi) {
    for (long long f = lo; f < hi; ++f) ratio[f] = ratio_of(f);
  });
  std::vector<std::vector<int>> target_tris(num_rows);
  for (Eigen::Index f = 0; f < num_tris; ++f)
    for (Eigen::Index k = 0; k < slots.cols(); ++k)
      if (slots(f, k) >= 0) target_tris[slots(f, k)].push_back(static_cast<int>(f));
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
  slid->assign(num_rows, 0);
  params->assign(num_rows, Vector2d::Zero());
  if (todo.empty()) return stats;

  const Points parametric = *positions;
  // Worst ratio over the triangles of row b with its node at p.
  auto worst_with = [&](int b, const Vector3d& p) {
    const Eigen::RowVector3d keep = positions->row(b);
    positions->row(b) = p.transpose();
    double worst = std::numeric_limits<double>::infinity();
    for (int f : target_tris[b]) worst = std::min(worst, ratio_of(f));
    positions->row(b) = keep;
    return worst;
  };
  for (int pass = 0; pass < options.passes && !todo.empty(); ++pass) {
    std::vector<int> rows;
    for (int f : todo)
      for (Eigen::Index k = 0; k < slots.cols(); ++k)
        if (slots(f, k) >= 0) rows.push_back(slots(f, k));
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    for (int b : rows) {
      SlotFrame frame = frames[b];
      if ((*slid)[b]) frame.param = (*params)[b];  // slid in an earlier pass: from there
      const TargetSpace space(mesh, model, frame, positions->row(b).transpose());
      if (!space.usable()) continue;
      const Vector3d parametric_b = parametric.row(b).transpose();
      // Score: the worst ratio up to the goal, then the distance to the parametric target.
      auto better = [&](double worst, const Vector3d& p, double best_worst, const Vector3d& best_p) {
        const double a = std::min(worst, options.goal), c = std::min(best_worst, options.goal);
        if (a != c) return a > c;
        return (p - parametric_b).norm() < (best_p - parametric_b).norm();
      };
      Vector3d best_p = positions->row(b).transpose();
      Vector2d best_param = (*params)[b];
      double best_worst = worst_with(b, best_p);
      if (best_worst >= options.goal) continue;
      Vector2d best_q = space.origin();
      // Coarse grid around the parametric position, then a finer one around the best point.
      const Vector2d center = space.origin();
      const double along = space.along(), across = space.across();
      for (int level = 0; level < 3; ++level) {
        const double step = 0.05 / std::pow(4.0, level) * space.scale();
        const Vector2d c = level == 0 ? center : best_q;
        const int ns = level == 0 ? static_cast<int>(std::round(along / step)) : 4;
        const int nr = across > 0 ? (level == 0 ? static_cast<int>(std::round(across / step)) : 4) : 0;
        for (int i = -ns; i <= ns; ++i)
          for (int j = -nr; j <= nr; ++j) {
            const Vector2d q = c + Vector2d(i * step, j * step);
            if (!space.inside(q)) continue;
            Vector3d p;
            Vector2d param;
            if (!space.point(q, options.jump_factor, &p, &param)) continue;
            const double worst = worst_with(b, p);
            if (better(worst, p, best_worst, best_p)) {
              best_worst = worst;
              best_p = p;
              best_q = q;
              best_param = param;
            }
          }
      }
      if ((best_p - positions->row(b).transpose()).norm() > 0) {
        positions->row(b) = best_p.transpose();
        (*params)[b] = best_param;
        (*slid)[b] = 1;
        for (int f : target_tris[b]) ratio[f] = ratio_of(f);
      }
    }
    todo = at_most(below);
  }
  // A triangle that still folds gets its parametric nodes back (the curving then curves those
  // edges partway rather than exactly on a slid but folded corner); that may fold a neighbour slid
  // jointly with it, so until no folded triangle has a slid node.
  std::vector<int> folds = at_most(0);
  for (bool again = true; again;) {
    again = false;
    for (int f : folds)
      for (Eigen::Index k = 0; k < slots.cols(); ++k) {
        const int b = slots(f, k);
        if (b < 0 || !(*slid)[b]) continue;
        positions->row(b) = parametric.row(b);
        (*slid)[b] = 0;
        again = true;
        for (int g : target_tris[b]) ratio[g] = ratio_of(g);
      }
    folds = at_most(0);
  }
  stats.slid = static_cast<int>(std::count(slid->begin(), slid->end(), 1));
  stats.folded_after = static_cast<int>(folds.size());
  return stats;
}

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
  const auto tri_targets = triangle_targets(mesh, *targets);
  std::vector<SlotFrame> frames(targets->edges.rows());
  for (Eigen::Index b = 0; b < targets->edges.rows(); ++b) {
    SlotFrame& frame = frames[b];
    frame.dim = targets->dim(b);
    frame.entity = targets->entity(b);
    frame.a = targets->edges(b, 0);
    frame.b = targets->edges(b, 1);
    frame.mid = 0.5 * (mesh.vertices.row(frame.a) + mesh.vertices.row(frame.b)).transpose();
  }
  std::vector<char> slid;
  std::vector<Vector2d> params;
  const SlideStats stats = slide_slots(
      mesh, model, options, tri_targets, frames,
      [&](Eigen::Index f) { return jacobian_ratio(mesh, targets->midpoints, tri_targets, f); }, &targets->midpoints,
      &slid, &params);
  std::vector<int> slid_rows;
  for (Eigen::Index b = 0; b < targets->edges.rows(); ++b)
    if (slid[b]) slid_rows.push_back(static_cast<int>(b));
  if (!slid_rows.empty()) compute_target_parameters(mesh, model, slid_rows, options.threads, targets);
  return stats;
}

SlideStats slide_folding_order_p_targets(const TetMesh& mesh, const OrderPLayout& layout, const CadModel& model,
                                         const SlideOptions& options, OrderPTargets* targets,
                                         std::vector<int>* slid_nodes) {
  const int p = layout.order;
  Tags dim, entity;
  classify_order_p_nodes(mesh, layout, &dim, &entity);
  const std::vector<MultiIndex> lattice = tri_lattice(p);
  const bool placed_known = targets->unplaced.size() == static_cast<std::size_t>(layout.num_nodes);
  SlotTable slots(layout.tri_nodes.rows(), layout.tri_nodes.cols() - 3);
  std::vector<SlotFrame> frames(layout.num_nodes);
  for (Eigen::Index f = 0; f < layout.tri_nodes.rows(); ++f)
    for (Eigen::Index k = 3; k < layout.tri_nodes.cols(); ++k) {
      const int node = layout.tri_nodes(f, k);
      const bool on_cad = (dim(node) == 1 || dim(node) == 2) && entity(node) > 0;
      slots(f, k - 3) = on_cad && !(placed_known && targets->unplaced[node]) ? node : -1;
      SlotFrame& frame = frames[node];
      if (slots(f, k - 3) < 0 || frame.dim > 0) continue;
      frame.dim = dim(node);
      frame.entity = entity(node);
      frame.scale = 2.0 / p;
      frame.has_param = true;
      frame.param = targets->param.row(node).transpose();
      frame.mid = Vector3d::Zero();
      const MultiIndex& a = lattice[static_cast<std::size_t>(k)];
      std::vector<int> support;
      for (int c = 0; c < 3; ++c)
        if (a[c] > 0) support.push_back(c);
      for (int c : support) frame.mid += double(a[c]) / p * mesh.vertices.row(mesh.boundary_triangles(f, c)).transpose();
      if (support.size() == 2) {  // an edge node: its edge, from the corner it is measured from
        frame.a = mesh.boundary_triangles(f, support[0]);
        frame.b = mesh.boundary_triangles(f, support[1]);
        frame.centre = double(a[support[1]]) / p;
        continue;
      }
      // A face node: its triangle's longest edge (the unit of place_order_p_nodes' jump limit).
      double longest = -1;
      for (int c = 0; c < 3; ++c) {
        const int u = mesh.boundary_triangles(f, c), v = mesh.boundary_triangles(f, (c + 1) % 3);
        const double length = (mesh.vertices.row(u) - mesh.vertices.row(v)).norm();
        if (length > longest) longest = length, frame.a = u, frame.b = v;
      }
    }
  const TriBasis basis = make_tri_basis(p);
  auto ratio_of = [&](Eigen::Index f) {
    Eigen::Matrix<double, Eigen::Dynamic, 3> x(layout.tri_nodes.cols(), 3);
    for (Eigen::Index k = 0; k < x.rows(); ++k) x.row(k) = targets->position.row(layout.tri_nodes(f, k));
    return curved_triangle_spread(basis, x);
  };
  std::vector<char> slid;
  std::vector<Vector2d> params;
  const SlideStats stats = slide_slots(mesh, model, options, slots, frames, ratio_of, &targets->position, &slid, &params);
  if (slid_nodes) slid_nodes->clear();
  for (int node = 0; node < layout.num_nodes; ++node) {
    if (!slid[node]) continue;
    targets->param.row(node) = params[node].transpose();
    if (slid_nodes) slid_nodes->push_back(node);
  }
  return stats;
}

}  // namespace curvemesh
