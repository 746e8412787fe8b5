#include "curvemesh/curving/curving.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/curving/band.h"
#include "curvemesh/curving/control_net.h"
#include "curvemesh/curving/local_step.h"
#include "curvemesh/curving/theta.h"
#include "curvemesh/bezier/certified_theta.h"
#include "curvemesh/core/parallel.h"
#include "curving/loop_parts.h"

namespace curvemesh {
namespace {

// Target control point per control-net node, and which nodes are prescribed.
struct Prescription {
  std::vector<char> fixed;  // #N
  Points target;            // #N by 3 (rows of non-fixed nodes unused)
  std::vector<int> moving;  // fixed nodes whose target differs from their start (edge nodes)
};

Prescription prescribe(const TetMesh& mesh, const ControlNet& net, const Points& start, const BoundaryTargets& targets) {
  Prescription p;
  p.fixed.assign(net.num_nodes(), 0);
  for (Eigen::Index i = 0; i < net.sub_tris.size(); ++i) p.fixed[net.sub_tris.data()[i]] = 1;
  p.target = start;
  CURVEMESH_VERIFY(targets.midpoints.rows() == targets.edges.rows(), Stage::curving, ExitCode::curving,
                   "boundary targets: " << targets.edges.rows() << " edges but " << targets.midpoints.rows()
                                        << " mid-points");
  for (Eigen::Index b = 0; b < targets.edges.rows(); ++b) {
    const int i = targets.edges(b, 0), j = targets.edges(b, 1);
    const int e = find_edge(net.edges.edges, i, j);
    CURVEMESH_VERIFY(e >= 0, Stage::curving, ExitCode::curving,
                     "boundary target for (" << i << "," << j << ") which is not a mesh edge");
    const int node = net.num_vertices + e;
    p.fixed[node] = 1;
    p.target.row(node) = bezier_from_lagrange(start.row(i), start.row(j), targets.midpoints.row(b));
    p.moving.push_back(node);
  }
  std::sort(p.moving.begin(), p.moving.end());
  p.moving.erase(std::unique(p.moving.begin(), p.moving.end()), p.moving.end());
  return p;
}

// A boundary triangle whose curved edges leave a corner along (nearly) the same tangent (two CAD
// curves tangent at a CAD vertex: a zero-angle face corner) has a face corner Jacobian near zero or
// negative, and so has every element on it whatever the interior nodes do. Such edges are curved
// only partway: the largest common factor s of the two edges' displacements keeps the corner value
// (P_ab - a) x (P_ac - a) . n0 >= floor * its straight value (n0: straight normal).
// Only corners whose value at the full targets is <= 0 (the curved triangle itself folds there)
// are considered; thin ones are left exact. Returns how many edge targets were
// pulled back; `corners` gets the (corner vertex, boundary triangle) pairs where that happened.
int relax_face_corners(const ControlNet& net, const Points& straight, double floor, Prescription* p,
                       std::vector<std::pair<int, int>>* corners) {
  if (floor <= 0) return 0;
  std::vector<double> factor(net.num_nodes(), 1.0);
  // Corner k of a 6-node triangle and its two edge nodes, counter-clockwise.
  constexpr int kCorner[3][3] = {{0, 3, 5}, {1, 4, 3}, {2, 5, 4}};
  for (int pass = 0; pass < 3; ++pass)
    for (Eigen::Index f = 0; f < net.tri_nodes.rows(); ++f) {
      const Eigen::RowVector3d a0 = straight.row(net.tri_nodes(f, 0)), b0 = straight.row(net.tri_nodes(f, 1)),
                               c0 = straight.row(net.tri_nodes(f, 2));
      const Eigen::RowVector3d n0 = (b0 - a0).cross(c0 - a0);
      const double reference = 0.25 * n0.squaredNorm();  // corner value of the straight triangle
      if (!(reference > 0)) continue;
      for (const auto& corner : kCorner) {
        const int v = net.tri_nodes(f, corner[0]), e1 = net.tri_nodes(f, corner[1]), e2 = net.tri_nodes(f, corner[2]);
        const Eigen::RowVector3d d1 = p->target.row(e1) - straight.row(e1), d2 = p->target.row(e2) - straight.row(e2);
        const Eigen::RowVector3d u1 = straight.row(e1) - straight.row(v), u2 = straight.row(e2) - straight.row(v);
        auto value = [&](double s) {
          return (u1 + s * factor[e1] * d1).cross(u2 + s * factor[e2] * d2).dot(n0);
        };
        if (value(1.0) > 0) continue;  // only folded corners
        const double lo = detail::largest_share([&](double s) { return value(s) >= floor * reference; });
        factor[e1] *= lo;
        factor[e2] *= lo;
        corners->emplace_back(v, static_cast<int>(f));
      }
    }
  int relaxed = 0;
  for (int node : p->moving)
    if (factor[node] < 1.0) {
      p->target.row(node) = straight.row(node) + factor[node] * (p->target.row(node) - straight.row(node));
      ++relaxed;
    }
  return relaxed;
}

// Prescribes the carried edges' control points from their leaders' (after relax_face_corners, so
// that a pulled-back wall edge carries its pulled-back displacement). Returns how many.
int prescribe_carried(const ControlNet& net, const Points& start, const CarriedEdges& carried, Prescription* p) {
  CURVEMESH_VERIFY(carried.leaders.rows() == carried.edges.rows() && carried.weights.size() == carried.edges.rows(),
                   Stage::curving, ExitCode::curving, "carried edges: " << carried.edges.rows() << " edges but "
                   << carried.leaders.rows() << " leaders and " << carried.weights.size() << " weights");
  std::vector<std::pair<int, Eigen::RowVector3d>> moves;  // all computed from the boundary's targets first
  for (Eigen::Index c = 0; c < carried.edges.rows(); ++c) {
    const int e = find_edge(net.edges.edges, carried.edges(c, 0), carried.edges(c, 1));
    CURVEMESH_VERIFY(e >= 0, Stage::curving, ExitCode::curving,
                     "carried edge (" << carried.edges(c, 0) << "," << carried.edges(c, 1) << ") is not a mesh edge");
    const int node = net.num_vertices + e;
    p->fixed[carried.edges(c, 0)] = p->fixed[carried.edges(c, 1)] = 1;  // the corners stay too
    if (p->fixed[node]) continue;  // a boundary edge keeps its own target
    const int leader = carried.leaders(c, 0) < 0 ? -1 : find_edge(net.edges.edges, carried.leaders(c, 0), carried.leaders(c, 1));
    Eigen::RowVector3d target = start.row(node);
    if (leader >= 0) {
      const int l = net.num_vertices + leader;
      target += carried.weights(c) * (p->target.row(l) - start.row(l));
    }
    moves.emplace_back(node, target);
  }
  for (const auto& [node, target] : moves) {
    p->fixed[node] = 1;
    p->target.row(node) = target;
    p->moving.push_back(node);
  }
  std::sort(p->moving.begin(), p->moving.end());
  p->moving.erase(std::unique(p->moving.begin(), p->moving.end()), p->moving.end());
  return static_cast<int>(moves.size());
}

double max_gap(const Points& x, const Prescription& p) {
  double gap = 0;
  for (int node : p.moving) gap = std::max(gap, (p.target.row(node) - x.row(node)).norm());
  return gap;
}

void classify_nodes(const TetMesh& mesh, const ControlNet& net, QuadraticTetMesh* out) {
  const int nv = net.num_vertices, n = net.num_nodes();
  out->node_dim = Tags::Constant(n, 3);
  out->node_entity = Tags::Zero(n);
  // Interior: region of the (first) tet using the node.
  for (Eigen::Index t = mesh.tets.rows() - 1; t >= 0; --t)
    for (int k = 0; k < 10; ++k)
      out->node_entity(net.tet_nodes(t, k)) = mesh.tet_region.size() == mesh.tets.rows() ? mesh.tet_region(t) : 1;
  for (Eigen::Index f = mesh.boundary_triangles.rows() - 1; f >= 0; --f)
    for (int k = 3; k < 6; ++k) {
      out->node_dim(net.tri_nodes(f, k)) = 2;
      out->node_entity(net.tri_nodes(f, k)) =
          mesh.boundary_face.size() == mesh.boundary_triangles.rows() ? mesh.boundary_face(f) : 0;
    }
  for (Eigen::Index s = 0; s < mesh.curve_segments.rows(); ++s) {
    const int e = find_edge(net.edges.edges, mesh.curve_segments(s, 0), mesh.curve_segments(s, 1));
    if (e < 0) continue;
    out->node_dim(nv + e) = 1;
    out->node_entity(nv + e) = mesh.segment_curve.size() == mesh.curve_segments.rows() ? mesh.segment_curve(s) : 0;
  }
  if (mesh.vertex_on.dim.size() == nv && mesh.vertex_on.entity.size() == nv) {
    out->node_dim.head(nv) = mesh.vertex_on.dim;
    out->node_entity.head(nv) = mesh.vertex_on.entity;
  }
}

QuadraticTetMesh make_quadratic_mesh(const TetMesh& mesh, const ControlNet& net, const Points& control) {
  QuadraticTetMesh out;
  out.nodes = lagrange_from_bezier(control, net.edges.edges);
  out.tets = net.tet_nodes;
  out.tet_region = mesh.tet_region;
  out.boundary_triangles = net.tri_nodes;
  out.boundary_face = mesh.boundary_face;
  classify_nodes(mesh, net, &out);
  return out;
}

// node_param of the output mesh: the vertices' own CAD parameters, and the targets' for the edge
// nodes that have one.
// target_nodes: the output node of each target row.
void attach_node_parameters(const TetMesh& mesh, const ControlNet& net, const BoundaryTargets& targets,
                            QuadraticTetMesh* out, std::vector<int>* target_nodes) {
  out->node_param = Params::Zero(net.num_nodes(), 2);
  if (mesh.vertex_on.param.rows() == net.num_vertices) out->node_param.topRows(net.num_vertices) = mesh.vertex_on.param;
  const bool has_params = targets.params.rows() == targets.edges.rows();
  target_nodes->assign(targets.edges.rows(), -1);
  for (Eigen::Index b = 0; b < targets.edges.rows(); ++b) {
    const int e = find_edge(net.edges.edges, targets.edges(b, 0), targets.edges(b, 1));
    if (e < 0) continue;
    (*target_nodes)[b] = net.num_vertices + e;
    if (has_params) out->node_param.row(net.num_vertices + e) = targets.params.row(b);
  }
}

using Band = detail::Band<Tets10>;

// True when element t uses a node the band holds fixed but the problem does not: the band's
// artificial boundary is what limits the step there.
bool at_band_edge(const ControlNet& net, const Band& band, const std::vector<char>& prescribed, int t) {
  if (band.whole || t < 0) return false;
  for (int k = 0; k < 10; ++k) {
    const int node = net.tet_nodes(t, k);
    if (band.fixed[node] && !prescribed[node]) return true;
  }
  return false;
}

// Criterion certified: bezier's certified_theta (every Bézier coefficient of det J of every
// element stays >= alpha * its minimum on the current net). Only the band's elements move, so only
// they are checked. The control net's sub-tets are not constrained: a valid curved element may
// have a tangled net (the elasticity then assembles those sub-tets on their straight shape).
// `element_theta` (optional) gets each checked element's own θ, indexed like tet_nodes.
double certified_step(const Tets10& tet_nodes, const std::vector<int>* ids, const Points& x, const Points& u,
                      const CurvingOptions& options, int* limiting, std::vector<double>* element_theta) {
  CertifiedTheta c =
      certified_theta_detail(x, u, tet_nodes, options.alpha, 1.0, options.threads, element_theta != nullptr);
  *limiting = c.limiting_element >= 0 && ids ? (*ids)[c.limiting_element] : c.limiting_element;
  if (element_theta) *element_theta = std::move(c.element_theta);
  return c.theta;
}

}  // namespace

void summarize_face_corners(const TetMesh& mesh, const std::vector<std::pair<int, int>>& corners,
                            std::vector<int>* vertices, std::vector<std::pair<int, int>>* at_cad) {
  vertices->clear();
  at_cad->clear();
  const bool tagged = mesh.vertex_on.dim.size() == mesh.vertices.rows() &&
                      mesh.boundary_face.size() == mesh.boundary_triangles.rows();
  for (const auto& [v, f] : corners) {
    vertices->push_back(v);
    if (tagged && mesh.vertex_on.dim(v) == 0) at_cad->emplace_back(mesh.vertex_on.entity(v), mesh.boundary_face(f));
  }
  std::sort(vertices->begin(), vertices->end());
  vertices->erase(std::unique(vertices->begin(), vertices->end()), vertices->end());
  std::sort(at_cad->begin(), at_cad->end());
  at_cad->erase(std::unique(at_cad->begin(), at_cad->end()), at_cad->end());
}

const char* theta_criterion_name(ThetaCriterion criterion) {
  return criterion == ThetaCriterion::paper ? "paper" : "certified";
}
const char* curve_mode_name(CurveMode mode) { return mode == CurveMode::elastic ? "elastic" : "boundary-only"; }

const char* stop_reason_name(StopReason reason) {
  switch (reason) {
    case StopReason::none: return "none";
    case StopReason::converged: return "converged";
    case StopReason::stalled: return "stalled";
    case StopReason::slow: return "slow";
    case StopReason::max_iterations: return "max_iterations";
    case StopReason::boundary_only: return "boundary_only";
  }
  return "unknown";
}

CurvingResult curve_mesh(const TetMesh& mesh, const BoundaryTargets& targets, const CurvingOptions& options,
                         const Log& log, const CarriedEdges* carried) {
  Stopwatch total;
  CURVEMESH_VERIFY(options.alpha > 0 && options.alpha < 1, Stage::curving, ExitCode::usage,
                   "curving: alpha must be in (0, 1), got " << options.alpha);
  CurvingResult result;
  CurvingReport& report = result.report;
  report.criterion = options.criterion;
  report.mode = options.mode;
  report.diagonal = bbox_diagonal(mesh.vertices);

  Stopwatch phase;
  const ControlNet net = build_control_net(mesh, options.threads);
  const double net_seconds = phase.seconds();
  Points x = straight_control_points(mesh.vertices, net.edges.edges);
  Prescription p = prescribe(mesh, net, x, targets);
  // Folded corners are pulled back; thin ones (0 < value < floor) stay exact (the repair after the
  // loop takes what the loop cannot reach).
  const Points exact_targets = p.target;
  const std::vector<int> target_nodes = p.moving;
  std::vector<std::pair<int, int>> fold_corners;  // (mesh vertex, boundary triangle)
  report.relaxed_edges = relax_face_corners(net, x, options.face_corner_floor, &p, &fold_corners);
  if (report.relaxed_edges > 0) {
    std::vector<int> corners;
    std::vector<std::pair<int, int>> at_cad;
    summarize_face_corners(mesh, fold_corners, &corners, &at_cad);
    std::ostringstream os;
    os << "curving: " << report.relaxed_edges << " boundary edge(s) curved only partway: at full curvature their "
       << "curved boundary triangles fold at " << corners.size() << " corner(s), " << at_cad.size()
       << " (CAD vertex, face) corner(s) among them (typically two CAD curves meeting tangentially); pulled back to "
       << options.face_corner_floor << " of the straight corner Jacobian";
    log.info(os.str());
  }
  if (carried && carried->edges.rows() > 0) {
    const int n = prescribe_carried(net, x, *carried, &p);
    log.verbose("curving: " + std::to_string(n) + " interior edge(s) carried with their boundary edge");
  }
  const double tolerance = options.gap_tolerance_rel * report.diagonal;
  // Targets within tolerance of the start (e.g. on planes) are reached now: they do not drive the
  // elasticity and do not widen the band.
  std::vector<char> moving(net.num_nodes(), 0);
  {
    std::vector<int> kept;
    for (int node : p.moving)
      if ((p.target.row(node) - x.row(node)).norm() > tolerance) {
        moving[node] = 1;
        kept.push_back(node);
      } else {
        x.row(node) = p.target.row(node);
      }
    p.moving.swap(kept);
  }
  report.sub_tets = static_cast<int>(net.sub_tets.rows());
  for (Eigen::Index t = 0; t < net.tet_nodes.rows(); ++t) {
    bool all = true;
    for (int k = 0; k < 10 && all; ++k) all = p.fixed[net.tet_nodes(t, k)] != 0;
    report.fully_prescribed_elements += all;
  }
  report.min_sub_volume_initial = net.sub_tets.rows() ? detail::min_volume(x, net.sub_tets, options.threads) : 0;

  if (options.mode == CurveMode::boundary_only) {
    for (int node : p.moving) x.row(node) = p.target.row(node);
    report.stop_reason = StopReason::boundary_only;
    report.converged = true;
  } else {
    ElasticityOptions eopt = options.elasticity;
    eopt.threads = options.threads;
    // Sub-tets flattened below this fraction of their straight volume get their straight stiffness.
    constexpr double kReferenceFraction = 0.01;
    const Points straight = x;
    Band band;
    std::unique_ptr<ElasticitySolver> elastic;
    std::vector<double> element_stiffness(net.tet_nodes.rows(), 1.0);  // see stiffen_factor
    std::optional<NodeElements> around;  // built at the first partial step (most meshes have none)
    auto set_band = [&](int layers) {
      elastic.reset();
      band = detail::make_band(net.tet_nodes, net.sub_tets, 8, moving, p.fixed, layers);
      elastic = std::make_unique<ElasticitySolver>(band.whole ? net.sub_tets : band.sub_tets, net.num_nodes(),
                                                   band.fixed, eopt);
      elastic->set_reference_shape(straight, kReferenceFraction);
      if (report.stiffened_elements > 0)
        elastic->set_stiffness_factors(detail::sub_tet_factors(element_stiffness, band.whole ? nullptr : &band.elements, 8));
      report.band_elements = static_cast<int>(band.elements.size());
      report.free_dofs = elastic->free_dofs();
    };
    phase = Stopwatch();
    set_band(options.band_layers);
    if (log.enabled(LogLevel::verbose)) {
      std::ostringstream os;
      os << "curving: control net " << net_seconds << " s, band of " << report.band_elements << " elements ("
         << options.band_layers << " layers) and solver setup " << phase.seconds() << " s";
      log.verbose(os.str());
    }
    double level = options.alpha * report.min_sub_volume_initial;
    Points g = Points::Zero(x.rows(), 3);
    Points previous;
    report.stop_reason = StopReason::max_iterations;
    std::vector<double> gaps;  // at the start of each iteration
    for (;;) {
      const double gap = max_gap(x, p);
      if (const StopReason stop = detail::stop_before_iteration(gap, tolerance, report.iterations, options, &gaps);
          stop != StopReason::none) {
        report.stop_reason = stop;
        report.converged = stop == StopReason::converged;
        break;
      }
      for (int node : p.moving) g.row(node) = p.target.row(node) - x.row(node);
      Stopwatch watch;
      ElasticitySolveStats stats;
      const double final_tolerance = options.elasticity.cg_tolerance;
      const bool trial = options.trial_cg_tolerance > final_tolerance;
      // The remaining boundary data is (1 - θ) times the previous one: so is a good first guess.
      Points u = elastic->solve(x, g, &stats, previous.rows() ? &previous : nullptr,
                                trial ? options.trial_cg_tolerance : 0);
      report.solve_seconds += watch.seconds();
      const Tets& band_sub = band.whole ? net.sub_tets : band.sub_tets;
      const std::vector<int>* band_ids = band.whole ? nullptr : &band.elements;
      int limiting = -1;
      const bool per_element = options.stiffen_factor > 1 || options.local_step_sweeps > 0;
      std::vector<double> element_theta;  // criterion certified and per_element: θ of each band element
      auto step = [&](const Points& d) {
        Stopwatch w;
        double t;
        if (options.criterion == ThetaCriterion::paper) {
          t = paper_theta(x, d, band_sub, level, 1.0, options.threads, &limiting);
          if (limiting >= 0) limiting = band_ids ? (*band_ids)[limiting / 8] : limiting / 8;  // sub-tet -> tet
        } else {
          t = certified_step(band.whole ? net.tet_nodes : band.tet_nodes, band_ids, x, d, options, &limiting,
                             per_element ? &element_theta : nullptr);
        }
        report.theta_seconds += w.seconds();
        return t;
      };
      if (options.criterion == ThetaCriterion::paper && options.omega_reference == OmegaReference::per_iteration &&
          report.iterations > 0)
        level = options.alpha * detail::min_volume(x, net.sub_tets, options.threads);
      double theta = step(u);
      if (trial && theta < 1.0 && !stats.used_cholmod) {
        // The loose solve does not reach the targets in one step: a smoother (converged)
        // displacement is needed, the CG continues from where it stopped.
        watch = Stopwatch();
        ElasticitySolveStats more;
        u = elastic->refine(u, final_tolerance, &more);
        report.solve_seconds += watch.seconds();
        stats.solve_seconds += more.solve_seconds;
        stats.factor_seconds += more.factor_seconds;
        stats.cg_iterations += more.cg_iterations;
        stats.cg_error = more.cg_error;
        theta = step(u);
      }
      if (theta < 1.0 && options.local_step_sweeps > 0 && !element_theta.empty()) {
        const std::vector<int> near = detail::limiting_elements(element_theta, band_ids, theta, options);
        const LocalStepOptions local = detail::local_step_options(options);
        if (!around) around = node_elements(net.tet_nodes, net.num_nodes());
        const LocalStepStats ls = improve_step_locally(net.tet_nodes, *around, band.fixed, x, near, local, &u);
        report.locally_improved_nodes += ls.changed;
        if (ls.changed > 0) {
          const double before = theta;
          theta = step(u);
          if (log.enabled(LogLevel::verbose)) {
            std::ostringstream os;
            os << "curving: iteration " << report.iterations + 1 << ": step improved at " << ls.changed << " of "
               << ls.nodes << " free nodes of " << near.size() << " limiting elements, theta " << before << " -> "
               << theta;
            log.verbose(os.str());
          }
        }
      }
      report.limiting_element = limiting;
      ++report.iterations;
      report.theta.push_back(theta);
      if (log.enabled(LogLevel::verbose)) {
        std::ostringstream os;
        os << "curving: iteration " << report.iterations << " theta=" << theta << " gap=" << gap
           << " (rel " << gap / std::max(report.diagonal, 1e-300) << ") solve=" << stats.assembly_seconds << "+"
           << stats.factor_seconds << "+" << stats.solve_seconds << "s"
           << (stats.used_cholmod ? " cholmod" : " cg") << (stats.used_cholmod ? "" : " iterations=")
           << (stats.used_cholmod ? std::string() : std::to_string(stats.cg_iterations)) << (limiting >= 0 ? " limited by element " : "")
           << (limiting >= 0 ? std::to_string(limiting) : std::string()) << " band "
           << report.band_elements << " elements";
        log.verbose(os.str());
      }
      if (theta < options.min_theta) {
        report.stop_reason = StopReason::stalled;
        break;
      }
      if (detail::take_step(theta, u, p.moving, p.target, &x, &previous)) continue;
      detail::stiffen_after_partial_step(element_theta, band_ids, limiting, theta, options, 8, &element_stiffness,
                                         &report.stiffened_elements, elastic.get());
      if (!band.whole && (at_band_edge(net, band, p.fixed, limiting) ||
                          (report.theta.size() > 1 && theta <= report.theta[report.theta.size() - 2])))
        set_band(2 * band.layers);  // the band limits the step or the loop slows down: widen it
    }
  }
  for (int node : target_nodes)
    if (p.target.row(node) != exact_targets.row(node)) report.relaxed_nodes.push_back(node);
  summarize_face_corners(mesh, fold_corners, &report.relaxed_corner_vertices, &report.relaxed_cad_corners);
  report.boundary_gap_max = max_gap(x, p);
  report.boundary_gap_rel = report.diagonal > 0 ? report.boundary_gap_max / report.diagonal : 0;
  report.min_sub_volume_final = net.sub_tets.rows() ? detail::min_volume(x, net.sub_tets, options.threads) : 0;
  phase = Stopwatch();
  result.mesh = make_quadratic_mesh(mesh, net, x);
  attach_node_parameters(mesh, net, targets, &result.mesh, &result.target_nodes);
  result.control_points = std::move(x);
  report.seconds = total.seconds();
  if (log.enabled(LogLevel::verbose)) {
    std::ostringstream os;
    os << "curving: solves " << report.solve_seconds << " s, theta " << report.theta_seconds << " s, output "
       << phase.seconds() << " s";
    log.verbose(os.str());
  }
  {
    std::ostringstream os;
    os << "curving (" << curve_mode_name(options.mode) << ", " << theta_criterion_name(options.criterion)
       << "): " << report.iterations << " iterations, " << stop_reason_name(report.stop_reason) << ", gap " << report.boundary_gap_max
       << ", " << report.sub_tets << " sub-tets (band: " << report.band_elements << " of " << net.tet_nodes.rows()
       << " elements, " << report.free_dofs << " free DOFs; " << report.fully_prescribed_elements
       << " elements fully prescribed), " << report.stiffened_elements << " limiting elements stiffened, "
       << report.seconds << " s";
    log.info(os.str());
  }
  if (!report.converged && !options.allow_partial) {
    std::ostringstream os;
    os << "curving did not converge (" << stop_reason_name(report.stop_reason) << " after " << report.iterations
       << " iterations, last theta " << (report.theta.empty() ? 0.0 : report.theta.back())
       << "): remaining boundary gap " << report.boundary_gap_max << " (" << report.boundary_gap_rel
       << " of the diagonal)";
    if (report.limiting_element >= 0) {
      bool all_fixed = true;
      for (int k = 0; k < 10; ++k) all_fixed = all_fixed && p.fixed[net.tet_nodes(report.limiting_element, k)];
      os << "; limited by element " << report.limiting_element
         << (all_fixed ? " whose nodes are all on the boundary (the elasticity cannot help it: refine there)" : "");
    }
    throw Error(Stage::curving, ExitCode::curving, os.str());
  }
  return result;
}

}  // namespace curvemesh
