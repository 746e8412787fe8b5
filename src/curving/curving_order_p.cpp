#include "curvemesh/curving/curving_order_p.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>

#include "curvemesh/bezier/certified_theta.h"
#include "curvemesh/bezier/order_p.h"
#include "curvemesh/core/error.h"
#include "curvemesh/core/geometry.h"
#include "curvemesh/curving/band.h"
#include "curvemesh/curving/elasticity.h"
#include "curvemesh/curving/local_step.h"
#include "curvemesh/curving/theta.h"
#include "curving/loop_parts.h"

namespace curvemesh {
namespace {

using Band = detail::Band<NodeIndices>;

Eigen::Matrix<double, Eigen::Dynamic, 3> triangle_rows(const Points& x, const NodeIndices& tris, Eigen::Index f) {
  Eigen::Matrix<double, Eigen::Dynamic, 3> out(tris.cols(), 3);
  for (Eigen::Index k = 0; k < tris.cols(); ++k) out.row(k) = x.row(tris(f, k));
  return out;
}

// P2's pull-back of folded face corners (curve_mesh, face_corner_floor) at order p: a boundary
// triangle that folds at its targets (a Jacobian coefficient <= 0: two CAD curves tangent at a
// corner, a curve bulging across a thin triangle) can make no element on it valid. Its nodes'
// displacements (target - straight) are scaled by the largest common factor keeping its spread
// (curved_triangle_spread) >= floor; a node shared by several such triangles takes the smallest.
// Three passes, as neighbours change. Returns the target rows (Lagrange) it changed.
std::vector<int> relax_folded_triangles(const OrderPLayout& l, const Points& straight, double floor, Points* target) {
  if (floor <= 0) return {};
  const TriBasis basis = make_tri_basis(l.order);
  std::vector<double> factor(l.num_nodes, 1.0);
  for (int pass = 0; pass < 3; ++pass)
    for (Eigen::Index f = 0; f < l.tri_nodes.rows(); ++f) {
      const auto x0 = triangle_rows(straight, l.tri_nodes, f), x1 = triangle_rows(*target, l.tri_nodes, f);
      auto shape = [&](double s) {
        Eigen::Matrix<double, Eigen::Dynamic, 3> x = x0;
        for (Eigen::Index k = 3; k < x.rows(); ++k) x.row(k) += s * factor[l.tri_nodes(f, k)] * (x1.row(k) - x0.row(k));
        return x;
      };
      if (curved_triangle_spread(basis, shape(1.0)) > 0) continue;
      const double lo = detail::largest_share([&](double s) { return curved_triangle_spread(basis, shape(s)) >= floor; });
      for (Eigen::Index k = 3; k < l.tri_nodes.cols(); ++k) factor[l.tri_nodes(f, k)] *= lo;
    }
  std::vector<int> changed;
  for (int i = 0; i < l.num_nodes; ++i)
    if (factor[i] < 1.0) {
      target->row(i) = straight.row(i) + factor[i] * (target->row(i) - straight.row(i));
      changed.push_back(i);
    }
  return changed;
}

// After the loop: the boundary control points it left short of their goals move one at a time
// (Gauss-Seidel in node order, `sweeps` times), each to the point nearest its goal on the segment
// toward it (bisection) where every element around it keeps all its det J coefficients above
// kRepairFloor x its straight value (corners at x), or above its current minimum when that is
// lower. Only the final positions count (they are certified afterwards), so no path condition.
// The loop's θ is global: one element that blocks it leaves every boundary node short by the same
// share; this takes the others to the CAD. Returns the control points that reached their goal.
constexpr double kRepairFloor = 0.2;

// The loop refines the loose (trial) solve to the CG tolerance only when its step reaches this:
// far below, an element limits the step, not the solve's accuracy. Measured on block_533f P3
// (1 thread): trial 43 s (101 CG iterations) theta 0.058, refine 203 s (407 more) theta 0.084.
constexpr double kRefineFrom = 0.5;

double coefficient_min(const std::vector<Cubic>& cubics, double theta) {
  double m = HUGE_VAL;
  for (const Cubic& c : cubics) m = std::min(m, c[0] + theta * (c[1] + theta * (c[2] + theta * c[3])));
  return m;
}

int repair_short_nodes(const TetBasis& basis, const NodeIndices& tets, const NodeElements& around, const Points& goal,
                       const std::vector<int>& moving, double tolerance, int sweeps, Points* x) {
  int reached = 0;
  for (int sweep = 0; sweep < sweeps; ++sweep)
    for (int node : moving) {
      const Eigen::RowVector3d d = goal.row(node) - x->row(node);
      if (d.norm() <= tolerance) continue;
      std::vector<std::vector<Cubic>> cubics;
      std::vector<double> level;
      for (int i = around.start[node]; i < around.start[node + 1]; ++i) {
        const int e = around.elements[i];
        ElementPoints u = ElementPoints::Zero(tets.cols(), 3);
        for (Eigen::Index k = 0; k < tets.cols(); ++k)
          if (tets(e, k) == node) u.row(k) = d;
        cubics.push_back(tet_coefficient_cubics(basis, gather_element(*x, tets, e), u));
        const double straight = 6 * tet_volume(x->row(tets(e, 0)), x->row(tets(e, 1)), x->row(tets(e, 2)), x->row(tets(e, 3)));
        level.push_back(std::min(kRepairFloor * straight, coefficient_min(cubics.back(), 0.0)));
      }
      auto fits = [&](double theta) {
        for (size_t i = 0; i < cubics.size(); ++i)
          if (!(coefficient_min(cubics[i], theta) >= level[i] && coefficient_min(cubics[i], theta) > 0)) return false;
        return true;
      };
      if (fits(1.0)) {
        x->row(node) = goal.row(node);
        ++reached;
        continue;
      }
      double lo = 0, hi = 1;
      for (int it = 0; it < 30; ++it) {
        const double mid = 0.5 * (lo + hi);
        (fits(mid) ? lo : hi) = mid;
      }
      x->row(node) += lo * d;
    }
  return reached;
}

double max_gap(const Points& x, const Points& target, const std::vector<int>& moving) {
  double gap = 0;
  for (int node : moving) gap = std::max(gap, (target.row(node) - x.row(node)).norm());
  return gap;
}

}  // namespace

HighOrderCurvingResult curve_mesh_order_p(const TetMesh& mesh, const OrderPLayout& layout,
                                          const OrderPTargets& targets, const CurvingOptions& options,
                                          const Log& log) {
  Stopwatch total;
  CURVEMESH_VERIFY(options.alpha > 0 && options.alpha < 1, Stage::curving, ExitCode::usage,
                   "curving: alpha must be in (0, 1), got " << options.alpha);
  const int p = layout.order;
  const TetBasis basis = make_tet_basis(p);
  const SimplexConversion tri = make_tri_conversion(p);
  HighOrderCurvingResult result;
  CurvingReport& report = result.report;
  report.criterion = options.criterion;
  report.mode = options.mode;
  report.diagonal = bbox_diagonal(mesh.vertices);
  const int per = p * p * p;

  Points x = straight_nodes(mesh, layout);  // straight: Lagrange nodes = control points
  Points wanted = targets.position;
  const std::vector<int> relaxed = relax_folded_triangles(layout, x, options.face_corner_floor, &wanted);
  if (!relaxed.empty())
    log.info("curving: " + std::to_string(relaxed.size()) + " boundary node(s) curved only partway: at full "
             "curvature their curved boundary triangles fold; pulled back to " +
             std::to_string(options.face_corner_floor) + " of the straight Jacobian");
  const Points goal = mesh_to_bezier(tri, wanted, layout.tri_nodes);
  const std::vector<char>& fixed = targets.boundary;
  const double tolerance = options.gap_tolerance_rel * report.diagonal;
  std::vector<int> moving;
  std::vector<char> is_moving(layout.num_nodes, 0);
  for (int i = 0; i < layout.num_nodes; ++i) {
    if (!fixed[i]) continue;
    if ((goal.row(i) - x.row(i)).norm() > tolerance) {
      moving.push_back(i);
      is_moving[i] = 1;
    } else {
      x.row(i) = goal.row(i);
    }
  }
  Tets sub_tets(per * mesh.tets.rows(), 4);
  {
    const ElementIndices local[3] = {tet_sub_tets(p, 0), tet_sub_tets(p, 1), tet_sub_tets(p, 2)};
    for (Eigen::Index t = 0; t < mesh.tets.rows(); ++t) {
      const Eigen::RowVector3d x0 = mesh.vertices.row(mesh.tets(t, 0)), x1 = mesh.vertices.row(mesh.tets(t, 1)),
                               x2 = mesh.vertices.row(mesh.tets(t, 2)), x3 = mesh.vertices.row(mesh.tets(t, 3));
      const double length[3] = {(x2 + x3 - x1 - x0).squaredNorm(), (x1 + x2 - x3 - x0).squaredNorm(),
                                (x1 + x3 - x2 - x0).squaredNorm()};
      const int d = static_cast<int>(std::min_element(length, length + 3) - length);
      for (Eigen::Index r = 0; r < per; ++r)
        for (int c = 0; c < 4; ++c) sub_tets(per * t + r, c) = layout.tet_nodes(t, local[d](r, c));
    }
  }
  report.sub_tets = static_cast<int>(sub_tets.rows());
  for (Eigen::Index t = 0; t < layout.tet_nodes.rows(); ++t) {
    bool all = true;
    for (Eigen::Index k = 0; k < layout.tet_nodes.cols() && all; ++k) all = fixed[layout.tet_nodes(t, k)] != 0;
    report.fully_prescribed_elements += all;
  }
  report.min_sub_volume_initial = sub_tets.rows() ? detail::min_volume(x, sub_tets, options.threads) : 0;

  if (options.mode == CurveMode::boundary_only) {
    for (int node : moving) x.row(node) = goal.row(node);
    report.stop_reason = StopReason::boundary_only;
    report.converged = true;
  } else {
    ElasticityOptions eopt = options.elasticity;
    eopt.threads = options.threads;
    constexpr double kReferenceFraction = 0.01;  // as curve_mesh
    const Points straight = x;
    Band band;
    std::unique_ptr<ElasticitySolver> elastic;
    std::vector<double> element_stiffness(layout.tet_nodes.rows(), 1.0);
    std::optional<NodeElements> around;  // built at the first partial step
    auto set_band = [&](int layers) {
      elastic.reset();
      band = detail::make_band(layout.tet_nodes, sub_tets, per, is_moving, fixed, layers);
      elastic = std::make_unique<ElasticitySolver>(band.whole ? sub_tets : band.sub_tets, layout.num_nodes, band.fixed,
                                                   eopt);
      elastic->set_reference_shape(straight, kReferenceFraction);
      if (report.stiffened_elements > 0)
        elastic->set_stiffness_factors(
            detail::sub_tet_factors(element_stiffness, band.whole ? nullptr : &band.elements, per));
      report.band_elements = static_cast<int>(band.whole ? layout.tet_nodes.rows() : band.elements.size());
      report.free_dofs = elastic->free_dofs();
    };
    set_band(options.band_layers);
    Points g = Points::Zero(x.rows(), 3), previous;
    report.stop_reason = StopReason::max_iterations;
    std::vector<double> gaps;
    for (;;) {
      const double gap = max_gap(x, goal, moving);
      if (const StopReason stop = detail::stop_before_iteration(gap, tolerance, report.iterations, options, &gaps);
          stop != StopReason::none) {
        report.stop_reason = stop;
        report.converged = stop == StopReason::converged;
        break;
      }
      for (int node : moving) g.row(node) = goal.row(node) - x.row(node);
      Stopwatch watch;
      ElasticitySolveStats stats;
      const bool trial = options.trial_cg_tolerance > options.elasticity.cg_tolerance;
      Points u = elastic->solve(x, g, &stats, previous.rows() ? &previous : nullptr,
                                trial ? options.trial_cg_tolerance : 0);
      report.solve_seconds += watch.seconds();
      const std::vector<int>* band_ids = band.whole ? nullptr : &band.elements;
      int limiting = -1;
      const bool per_element = options.stiffen_factor > 1 || options.local_step_sweeps > 0;
      std::vector<double> element_theta;
      auto step = [&](const Points& d) {
        Stopwatch w;
        double t;
        if (options.criterion == ThetaCriterion::paper) {
          const Tets& band_sub = band.whole ? sub_tets : band.sub_tets;
          const double level = options.alpha * detail::min_volume(x, sub_tets, options.threads);
          t = paper_theta(x, d, band_sub, level, 1.0, options.threads, &limiting);
          if (limiting >= 0) limiting = band_ids ? (*band_ids)[limiting / per] : limiting / per;
        } else {
          CertifiedTheta c = certified_theta_detail(x, d, band.whole ? layout.tet_nodes : band.tet_nodes, basis,
                                                    options.alpha, 1.0, options.threads, per_element);
          limiting = c.limiting_element >= 0 && band_ids ? (*band_ids)[c.limiting_element] : c.limiting_element;
          element_theta = std::move(c.element_theta);
          t = c.theta;
        }
        report.theta_seconds += w.seconds();
        return t;
      };
      double theta = step(u);
      const double trial_theta = theta;
      ElasticitySolveStats more;
      if (trial && theta >= kRefineFrom && theta < 1.0 && !stats.used_cholmod) {
        watch = Stopwatch();
        u = elastic->refine(u, options.elasticity.cg_tolerance, &more);
        report.solve_seconds += watch.seconds();
        theta = step(u);
      }
      if (theta < 1.0 && options.local_step_sweeps > 0 && !element_theta.empty()) {
        const std::vector<int> near = detail::limiting_elements(element_theta, band_ids, theta, options);
        const LocalStepOptions local = detail::local_step_options(options);
        if (!around) around = node_elements(layout.tet_nodes, layout.num_nodes);
        const LocalStepStats ls = improve_step_locally(basis, layout.tet_nodes, *around, band.fixed, x, near, local, &u);
        report.locally_improved_nodes += ls.changed;
        if (ls.changed > 0) theta = step(u);
      }
      report.limiting_element = limiting;
      ++report.iterations;
      report.theta.push_back(theta);
      if (log.enabled(LogLevel::verbose)) {
        std::ostringstream os;
        os << "curving: order " << p << " iteration " << report.iterations << " theta=" << theta << " gap=" << gap
           << " band " << report.band_elements << " elements, solve " << stats.solve_seconds << " s ("
           << stats.cg_iterations << " CG iterations, theta " << trial_theta << ")";
        if (more.cg_iterations > 0) os << " + refine " << more.solve_seconds << " s (" << more.cg_iterations << ")";
        if (limiting >= 0) {
          int free = 0;
          for (Eigen::Index k = 0; k < layout.tet_nodes.cols(); ++k) free += !band.fixed[layout.tet_nodes(limiting, k)];
          os << ", limited by element " << limiting << " (" << free << " free nodes)";
        }
        log.verbose(os.str());
      }
      if (theta < options.min_theta) {
        report.stop_reason = StopReason::stalled;
        break;
      }
      if (detail::take_step(theta, u, moving, goal, &x, &previous)) continue;
      detail::stiffen_after_partial_step(element_theta, band_ids, limiting, theta, options, per, &element_stiffness,
                                         &report.stiffened_elements, elastic.get());
      if (!band.whole && report.theta.size() > 1 && theta <= report.theta[report.theta.size() - 2])
        set_band(2 * band.layers);
    }
  }
  if (!report.converged && options.mode == CurveMode::elastic && !moving.empty()) {
    Stopwatch watch;
    const NodeElements around = node_elements(layout.tet_nodes, layout.num_nodes);
    report.repair_targets = 0;
    for (int node : moving) report.repair_targets += (goal.row(node) - x.row(node)).norm() > tolerance;
    report.repaired_nodes =
        repair_short_nodes(basis, layout.tet_nodes, around, goal, moving, tolerance, 3, &x);
    report.repair_seconds = watch.seconds();
    report.converged = max_gap(x, goal, moving) <= tolerance;
    log.info("curving: the node-by-node repair brought " + std::to_string(report.repaired_nodes) + " of " +
             std::to_string(report.repair_targets) + " boundary control point(s) onto their targets in " +
             std::to_string(report.repair_seconds) + " s");
  }
  report.boundary_gap_max = max_gap(x, goal, moving);
  report.boundary_gap_rel = report.diagonal > 0 ? report.boundary_gap_max / report.diagonal : 0;
  report.min_sub_volume_final = sub_tets.rows() ? detail::min_volume(x, sub_tets, options.threads) : 0;

  HighOrderTetMesh& out = result.mesh;
  out.order = p;
  out.nodes = mesh_to_lagrange(basis.conversion, x, layout.tet_nodes);
  // A Lagrange node depends on all the control points of its edge or face: it is on its target
  // only when they all are. Those are put there exactly (the conversion back rounds); the others,
  // and those pulled back at folds, are listed.
  for (int i = 0; i < layout.num_nodes; ++i) {
    if (!fixed[i]) continue;
    const bool reached = (out.nodes.row(i) - wanted.row(i)).norm() <= tolerance;
    if (reached) out.nodes.row(i) = wanted.row(i);
    const bool unplaced = targets.unplaced.size() == fixed.size() && targets.unplaced[i];
    if (!reached || unplaced || std::binary_search(relaxed.begin(), relaxed.end(), i))
      report.relaxed_nodes.push_back(i);
  }
  report.relaxed_edges = static_cast<int>(report.relaxed_nodes.size());
  out.tets = layout.tet_nodes;
  out.tet_region = mesh.tet_region;
  out.boundary_triangles = layout.tri_nodes;
  out.boundary_face = mesh.boundary_face;
  classify_order_p_nodes(mesh, layout, &out.node_dim, &out.node_entity);
  out.node_param = targets.param;
  result.control_points = std::move(x);
  report.seconds = total.seconds();
  {
    std::ostringstream os;
    os << "curving (order " << p << ", " << curve_mode_name(options.mode) << ", "
       << theta_criterion_name(options.criterion) << "): " << report.iterations << " iterations, "
       << stop_reason_name(report.stop_reason) << ", gap " << report.boundary_gap_max << ", " << report.sub_tets
       << " sub-tets (band: " << report.band_elements << " of " << layout.tet_nodes.rows() << " elements, "
       << report.free_dofs << " free DOFs), " << report.stiffened_elements << " limiting elements stiffened, "
       << report.seconds << " s";
    log.info(os.str());
  }
  if (!report.converged && !options.allow_partial)
    throw Error(Stage::curving, ExitCode::curving,
                "curving (order " + std::to_string(p) + ") did not converge (" + stop_reason_name(report.stop_reason) +
                    "): remaining boundary gap " + std::to_string(report.boundary_gap_max));
  return result;
}

}  // namespace curvemesh
