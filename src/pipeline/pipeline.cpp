#include "curvemesh/pipeline/pipeline.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/curving/order_p_nodes.h"
#include "curvemesh/curving/targets.h"
#include "curvemesh/pipeline/attempt_policy.h"
#include "pipeline/input_mesh.h"
#include "pipeline/stages.h"

namespace curvemesh {
namespace pipeline_detail {

std::string fixed(double value, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << value;
  return os.str();
}

}  // namespace pipeline_detail
namespace {

using namespace pipeline_detail;

// Boundary triangle t: its CAD face, deviations, and its corners and mid-nodes (node:CAD dim/entity).
std::string triangle_line(const std::string& what, const QuadraticTetMesh& mesh, const FidelityReport& f, int t) {
  std::ostringstream os;
  os << "geometry: " << what << " on triangle " << t << " of CAD face " << mesh.boundary_face(t) << " (curved "
     << f.triangle_curved_deviation(t) << ", straight " << f.triangle_straight_deviation(t) << "), nodes";
  for (int k = 0; k < 6; ++k) {
    const int n = mesh.boundary_triangles(t, k);
    os << " " << n << ":" << mesh.node_dim(n) << "/" << mesh.node_entity(n);
  }
  return os.str();
}

// The triangle whose curved deviation is the largest multiple of its straight one (as
// max_triangle_deviation_ratio counts them); -1 when none counts.
int worst_ratio_triangle(const FidelityReport& f, double diagonal) {
  int worst = -1;
  double ratio = 0;
  for (Eigen::Index t = 0; t < f.triangle_curved_deviation.size(); ++t) {
    if (!(f.triangle_straight_deviation(t) > 1e-9 * diagonal)) continue;
    const double r = f.triangle_curved_deviation(t) / f.triangle_straight_deviation(t);
    if (r > ratio) ratio = r, worst = static_cast<int>(t);
  }
  return worst;
}

std::vector<std::vector<int>> all_face_solids(const CadModel& model) {
  std::vector<std::vector<int>> result(model.info.faces);
  for (int f = 1; f <= model.info.faces; ++f) result[f - 1] = face_solids(model, f);
  return result;
}


// The boundary nodes of `curved` farther than the curving's gap tolerance from their targets, with
// those targets (exact CAD points and parameters).
std::vector<RepairTarget> nodes_short_of_targets(const BoundaryTargets& targets, const CurvingOptions& options,
                                                 const CurvingResult& curved) {
  const double tolerance = options.gap_tolerance_rel * curved.report.diagonal;
  const bool has_params = targets.params.rows() == targets.midpoints.rows();
  std::vector<RepairTarget> wanted;
  for (size_t b = 0; b < curved.target_nodes.size(); ++b) {
    RepairTarget t;
    t.node = curved.target_nodes[b];
    if (t.node < 0) continue;
    t.position = targets.midpoints.row(b).transpose();
    if (has_params) t.param = targets.params.row(b).transpose();
    if ((curved.mesh.nodes.row(t.node).transpose() - t.position).norm() > tolerance) wanted.push_back(t);
  }
  return wanted;
}

// Records in `c` the nodes left off the CAD (`held`) as held back, with the corners of the
// boundary triangles' edges and faces they are on (summarize_face_corners); `mesh` of order `order`.
template <typename Mesh>
void record_held_back(const TetMesh& volume, const Mesh& mesh, int order, std::vector<int> held, CurvingReport* c) {
  std::sort(held.begin(), held.end());
  const std::vector<MultiIndex> lattice = tri_lattice(order);
  std::vector<std::pair<int, int>> corners;  // (mesh vertex, boundary triangle)
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
    for (Eigen::Index k = 3; k < mesh.boundary_triangles.cols(); ++k)
      if (std::binary_search(held.begin(), held.end(), mesh.boundary_triangles(f, k)))
        for (int corner = 0; corner < 3; ++corner)
          if (lattice[static_cast<std::size_t>(k)][corner] > 0)
            corners.emplace_back(mesh.boundary_triangles(f, corner), static_cast<int>(f));
  summarize_face_corners(volume, corners, &c->relaxed_corner_vertices, &c->relaxed_cad_corners);
  c->relaxed_edges = static_cast<int>(held.size());
  c->relaxed_nodes = std::move(held);
}

// Runs the repair on `wanted` (mesh of order `order`) and records its outcome in `c`: the counts
// (added to any the loop made), converged, and as held back the nodes it could not bring onto the
// CAD together with `held` (nodes that had no CAD target to go to).
template <typename Mesh>
void repair_and_hold_back(const TetMesh& volume, const CadModel& cad, const std::vector<RepairTarget>& wanted,
                          std::vector<int> held, const CurvingOptions& options, int order, Mesh* mesh,
                          CurvingReport* c, const Log& log) {
  RepairOptions repair;
  repair.threads = options.threads;
  repair.deadline = options.deadline;
  const RepairReport r = repair_boundary(cad, wanted, repair, mesh, log);
  c->repair_targets += r.targets;
  c->repaired_nodes += r.reached;
  c->repair_seconds += r.seconds;
  log.info("curving: the repair brought " + std::to_string(r.reached) + " of " + std::to_string(r.targets) +
           " boundary node(s) onto the CAD in " + std::to_string(r.rounds) + " round(s), worst q " +
           fixed(r.min_quality_after, 4) + " [" + fixed(r.seconds, 2) + " s]");
  c->converged = true;
  held.insert(held.end(), r.unreached.begin(), r.unreached.end());
  record_held_back(volume, *mesh, order, std::move(held), c);
  c->boundary_gap_max = r.gap_after;
  c->boundary_gap_rel = c->diagonal > 0 ? r.gap_after / c->diagonal : 0;
}

// Brings the boundary nodes that `curved` left short of their parametric targets (not reached, or
// held back at folded face corners) onto the CAD with the optimiser's repair, which slides a
// target out of reach along the CAD. The nodes it cannot bring there are held back: the attempt
// is done (converged) with them off the CAD, and the policy decides whether to refine there.
void repair_onto_cad(const TetMesh& volume, const CadModel& cad, const BoundaryTargets& targets,
                     const CurvingOptions& options, CurvingResult* curved, const Log& log) {
  CurvingReport& c = curved->report;
  // Where targets fold their boundary triangles, all the triangle's mid-nodes slide first
  // (slide_folding_targets: on the triangles alone, cheap); the repair slides further those whose
  // slid target is still out of reach.
  BoundaryTargets goal = targets;
  if (c.relaxed_edges > 0) {
    SlideOptions slide;
    slide.threads = options.threads;
    c.slid_targets = slide_folding_targets(volume, cad, slide, &goal).slid;
  }
  const std::vector<RepairTarget> wanted = nodes_short_of_targets(goal, options, *curved);
  if (wanted.empty()) return;
  repair_and_hold_back(volume, cad, wanted, {}, options, 2, &curved->mesh, &c, log);
}

// The order-p Lagrange mesh's control net (after the repair or the optimiser moved its nodes).
void refresh_control_points(HighOrderCurvingResult* curved) {
  curved->control_points =
      mesh_to_bezier(make_tet_basis(curved->mesh.order).conversion, curved->mesh.nodes, curved->mesh.tets);
}

// repair_onto_cad at order p: the boundary nodes the order-p loop left short of their CAD targets
// (or pulled back at folded triangles) go to the repair, which slides a target out of reach along
// the CAD; as at P2, the targets of triangles that fold there slide first (all the triangle's
// nodes together), and a slid node goes to the repair too. Nodes with no CAD target
// (targets.unplaced) and those the repair cannot bring stay off it.
void repair_onto_cad_order_p(const TetMesh& volume, const OrderPLayout& layout, const CadModel& cad,
                             const OrderPTargets& targets, const CurvingOptions& options,
                             HighOrderCurvingResult* curved, const Log& log) {
  CurvingReport& c = curved->report;
  OrderPTargets goal = targets;
  std::vector<int> slid;
  if (c.relaxed_edges > 0) {
    SlideOptions slide;
    slide.threads = options.threads;
    const SlideStats s = slide_folding_order_p_targets(volume, layout, cad, slide, &goal, &slid);
    c.slid_targets = s.slid;
    log.verbose("curving: " + std::to_string(s.folded_before) + " boundary triangle(s) fold at their targets; " +
                std::to_string(s.slid) + " node target(s) slid along the CAD, " + std::to_string(s.folded_after) +
                " triangle(s) still fold");
  }
  std::vector<int> nodes = c.relaxed_nodes;
  const double tolerance = options.gap_tolerance_rel * c.diagonal;
  for (int node : slid)
    if ((curved->mesh.nodes.row(node) - goal.position.row(node)).norm() > tolerance) nodes.push_back(node);
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  std::vector<RepairTarget> wanted;
  std::vector<int> held;
  for (int node : nodes) {
    if (goal.unplaced.size() == goal.boundary.size() && goal.unplaced[node]) {
      held.push_back(node);
      continue;
    }
    RepairTarget t;
    t.node = node;
    t.position = goal.position.row(node).transpose();
    t.param = goal.param.row(node).transpose();
    wanted.push_back(t);
  }
  if (wanted.empty()) return;
  repair_and_hold_back(volume, cad, wanted, std::move(held), options, curved->mesh.order, &curved->mesh, &c, log);
  refresh_control_points(curved);
}

}  // namespace

namespace pipeline_detail {

CurvingResult curve_onto_cad(const TetMesh& volume, const CadModel& cad, const CurvingOptions& options,
                             const Log& log, const CarriedEdges* following) {
  BoundaryTargets targets = compute_boundary_targets(volume, cad, log);
  CarriedEdges carried;
  if (following && following->edges.rows() > 0) {
    int side_edges = 0;
    carried = carry_layer_curving(volume, cad, *following, &targets, &side_edges);
    log.verbose("curving: the boundary layer's edges curve with the wall at their base: " + std::to_string(side_edges) +
                " on side faces, " + std::to_string(carried.edges.rows()) + " inside");
  }
  // The naive baseline curves the boundary alone.
  CurvingResult curved = curve_mesh(volume, targets, options, log, options.mode == CurveMode::elastic ? &carried : nullptr);
  if (options.mode == CurveMode::elastic) repair_onto_cad(volume, cad, targets, options, &curved, log);
  return curved;
}

HighOrderCurvingResult curve_onto_cad_order_p(const TetMesh& volume, const CadModel& cad, int order,
                                              const CurvingOptions& options, const Log& log) {
  const OrderPLayout layout = order_p_layout(volume, order);
  TargetOptions target_options;
  target_options.threads = options.threads;
  const OrderPTargets targets = place_order_p_nodes(volume, layout, cad, target_options, log);
  HighOrderCurvingResult curved = curve_mesh_order_p(volume, layout, targets, options, log);
  if (options.mode == CurveMode::elastic) repair_onto_cad_order_p(volume, layout, cad, targets, options, &curved, log);
  return curved;
}

void enter_stage(const PipelineOptions& options, const Deadline& deadline, Stage stage, const char* where) {
  check_deadline(deadline, stage, where);
  if (options.on_stage) options.on_stage(stage);
}

// Certifies and measures result->curving's mesh (order 2) or result->high_order's (orders 3, 4)
// into result's quality facts.
void certify_stage(const PipelineOptions& options, const Deadline& deadline, PipelineResult* result, const Log& log) {
  StageTimings* t = &result->timings;
  CertifyOptions certify_options = options.certify;
  certify_options.threads = options.threads;
  certify_options.deadline = deadline;
  enter_stage(options, deadline, Stage::quality, "certification");
  const bool order_p = result->high_order.has_value();  // orders 3, 4: no worst-element location yet
  result->certification = timed(t->quality_certify, [&] {
    if (order_p) {
      const HighOrderTetMesh& m = result->high_order->mesh;
      return certify(m.nodes, m.tets, make_tet_basis(m.order), certify_options);
    }
    return certify(result->curving->mesh.nodes, result->curving->mesh.tets, certify_options);
  });
  result->quality = quality_report(*result->certification);
  FidelityOptions fidelity_options = options.fidelity;
  fidelity_options.threads = options.threads;
  check_deadline(deadline, Stage::quality, "distance to the CAD");
  result->fidelity = timed(t->quality_fidelity, [&] {
    return order_p ? geometric_fidelity(result->cad, result->high_order->mesh, fidelity_options)
                   : geometric_fidelity(result->cad, result->curving->mesh, fidelity_options);
  });
  t->quality += t->quality_certify + t->quality_fidelity;
  if (!order_p) {
    result->worst_element = timed(t->quality, [&] {
      return locate_worst_element(result->cad, result->curving->mesh, scaled_jacobians(*result->certification));
    });
    log.verbose("quality: " + worst_element_line(*result->worst_element));
  }
  log.info("quality: " + summary_line(*result->quality) + " [" + fixed(t->quality, 2) + " s]");
  log.info("geometry: boundary nodes within " + fixed(result->fidelity->max_node_distance_rel * 1e9, 3) +
           "e-9 x diagonal of the CAD; curved faces deviate " + fixed(result->fidelity->max_curved_deviation_rel, 6) +
           " x diagonal (straight: " + fixed(result->fidelity->max_straight_deviation_rel, 6) + ")");
  if (order_p) return;
  const FidelityReport& f = *result->fidelity;
  if (f.worst_triangle >= 0) log.verbose(triangle_line("largest curved deviation", result->curving->mesh, f, f.worst_triangle));
  const int worst_ratio = worst_ratio_triangle(f, result->cad.info.bbox_diagonal);
  if (worst_ratio >= 0) log.verbose(triangle_line("largest curved/straight ratio", result->curving->mesh, f, worst_ratio));
}

void optimize_and_certify(const PipelineOptions& options, const Deadline& deadline, PipelineResult* result,
                          const Log& log) {
  StageTimings* t = &result->timings;
  const bool order_p = result->high_order.has_value();
  if (options.optimize) {
    if (options.histogram_before_optimize && !order_p) {
      CertifyOptions certify_options = options.certify;
      certify_options.threads = options.threads;
      result->histogram_before_optimize = timed(t->quality, [&] {
        return quality_report(certify(result->curving->mesh.nodes, result->curving->mesh.tets, certify_options)).histogram;
      });
    }
    OptimizeOptions optimize_options = options.optimize_options;
    optimize_options.threads = options.threads;
    optimize_options.deadline = deadline;
    if (!order_p && result->tet_layer.size() == result->curving->mesh.tets.rows())  // a boundary layer keeps its shape
      for (Eigen::Index t = 0; t < result->tet_layer.size(); ++t)
        optimize_options.keep_shape.push_back(result->tet_layer(t) > 0 ? 1 : 0);
    enter_stage(options, deadline, Stage::optimize, "start");
    result->optimization = timed(t->optimize, [&] {
      if (order_p) {
        HighOrderCurvingResult& h = *result->high_order;
        const OptimizeReport o = optimize_quality(result->cad, h.report.relaxed_nodes, optimize_options, &h.mesh, log);
        refresh_control_points(&h);
        return o;
      }
      return optimize_quality(result->cad, result->curving->report.relaxed_nodes, optimize_options,
                              &result->curving->mesh, log);
    });
    const OptimizeReport& o = *result->optimization;
    log.info("optimize: " + std::to_string(o.bad_elements) + " element(s) below " + fixed(o.threshold, 2) +
             " in " + std::to_string(o.patches) + " patch(es), " + std::to_string(o.moved_nodes) +
             " node(s) moved; worst coefficient quality " + fixed(o.min_quality_before, 4) + " -> " +
             fixed(o.min_quality_after, 4) + " [" + fixed(t->optimize, 2) + " s]");
  }
  certify_stage(options, deadline, result, log);
}

void load_cad_stage(const PipelineOptions& options, const Deadline& deadline, PipelineResult* result, const Log& log) {
  enter_stage(options, deadline, Stage::cad, "start");
  CadOptions cad_options = options.cad;
  cad_options.deadline = deadline;
  cad_options.threads = options.threads;
  result->cad = timed(result->timings.cad, [&] { return load_cad(options.input, cad_options, log); });
  check_deadline(deadline, Stage::cad, "after loading");
  const CadInfo& info = result->cad.info;
  log.info("cad: " + std::to_string(info.solids) + " solid(s), " + std::to_string(info.faces) + " faces, " +
           std::to_string(info.edges) + " edges, units " + info.units + ", diagonal " +
           fixed(info.bbox_diagonal, 4) + (info.sewn ? " (sewn)" : "") + " [" + fixed(result->timings.cad, 2) + " s]");
  result->mesh_unit = io::mesh_unit(options.units, info.units, info.unit_in_meters);
}

CurvingOptions attempt_curving_options(const PipelineOptions& options, const Deadline& deadline) {
  CurvingOptions curving_options = options.curving;
  curving_options.threads = options.threads;
  curving_options.deadline = deadline;
  curving_options.allow_partial = true;  // the repair takes over where the loop stops
  return curving_options;
}

}  // namespace pipeline_detail

namespace {

// Size points at the face corners of the nodes curving left off the CAD, except CAD cusps (which
// fold at any size): thresholds.refine_fraction of the corner's shortest boundary edge.
std::vector<SizePoint> refinement_at_held_back_corners(const TetMesh& volume, const CadModel& cad,
                                                       const CurvingReport& curving,
                                                       const AttemptThresholds& thresholds) {
  std::vector<double> shortest(volume.vertices.rows(), std::numeric_limits<double>::infinity());
  const Tris& tris = volume.boundary_triangles;
  for (Eigen::Index f = 0; f < tris.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = tris(f, k), b = tris(f, (k + 1) % 3);
      const double length = (volume.vertices.row(a) - volume.vertices.row(b)).norm();
      shortest[a] = std::min(shortest[a], length);
      shortest[b] = std::min(shortest[b], length);
    }
  std::vector<SizePoint> points;
  for (int v : curving.relaxed_corner_vertices) {
    if (volume.vertex_on.dim.size() == volume.vertices.rows() && volume.vertex_on.dim(v) == 0) {
      bool cusp = false;
      for (const auto& [vertex, face] : curving.relaxed_cad_corners)
        cusp = cusp || (vertex == volume.vertex_on.entity(v) &&
                        face_corner_angle_deg(cad, face, vertex) < thresholds.cusp_angle_deg);
      if (cusp) continue;
    }
    if (std::isfinite(shortest[v]))
      points.push_back({volume.vertices.row(v).transpose(), thresholds.refine_fraction * shortest[v]});
  }
  return points;
}

// The attempt's outcome from its curving report (nodes left off the CAD, refinable corners) into
// `outcome`; returns the size points the next attempt refines at (empty when none are off the CAD).
std::vector<SizePoint> take_curving_outcome(const TetMesh& volume, const CadModel& cad, const CurvingReport& curving,
                                            const AttemptThresholds& thresholds, AttemptOutcome* outcome) {
  outcome->nodes_off_cad = curving.relaxed_edges;
  if (curving.relaxed_edges == 0) return {};
  std::vector<SizePoint> refinement = refinement_at_held_back_corners(volume, cad, curving, thresholds);
  outcome->refinable_corners = static_cast<int>(refinement.size());
  return refinement;
}

// mesh_surface with size points `kept`, then, while some triangles intersect others
// (TetGen would fail on them) and at most kSelfIntersectionFixes times, again with size points of
// 0.3 x their longest edge at their corners, added to `kept` (later attempts keep them).
constexpr int kSelfIntersectionFixes = 3;

// Size points from degenerate elements (a zero-length edge gives h = 0) refine nothing: dropped,
// so that a geometry problem does not come back as the surface stage's usage error.
void drop_degenerate(std::vector<SizePoint>& points) {
  points.erase(std::remove_if(points.begin(), points.end(),
                              [](const SizePoint& p) { return !(p.h > 0 && std::isfinite(p.h) && p.x.allFinite()); }),
               points.end());
}

SurfaceMesh mesh_surface_without_self_intersections(const CadModel& cad, SurfaceOptions options,
                                                    std::vector<SizePoint>& kept, const Log& log) {
  for (int fix = 0;; ++fix) {
    options.size_points = kept;
    drop_degenerate(options.size_points);
    SurfaceMesh surface = mesh_surface(cad, options, log);
    const std::vector<int> bad = self_intersecting_triangles(surface, cad);
    if (bad.empty() || fix == kSelfIntersectionFixes) {
      if (!bad.empty())
        log.info("surface: " + std::to_string(bad.size()) + " triangles still intersect others after " +
                 std::to_string(fix) + " local refinements");
      return surface;
    }
    for (int t : bad) {
      double longest = 0;
      for (int k = 0; k < 3; ++k)
        longest = std::max(longest, (surface.vertices.row(surface.triangles(t, k)) -
                                     surface.vertices.row(surface.triangles(t, (k + 1) % 3))).norm());
      for (int k = 0; k < 3; ++k) kept.push_back({surface.vertices.row(surface.triangles(t, k)).transpose(), 0.3 * longest});
    }
    log.info("surface: " + std::to_string(bad.size()) + " triangles intersect others; meshing again refined there");
  }
}

}  // namespace

double resolve_size(const PipelineOptions& options, const CadInfo& info) {
  const double diagonal = info.bbox_diagonal;
  // --size is in the mesh's unit (--units); the job runs in the file's.
  const double scale = io::mesh_unit(options.units, info.units, info.unit_in_meters).scale_from_file;
  const double size = options.size == 0 ? options.default_size_fraction * diagonal : options.size / scale;
  CURVEMESH_VERIFY(std::isfinite(size) && size > 0, Stage::cli, ExitCode::usage,
                   "invalid size " << size << " (must be > 0)");
  CURVEMESH_VERIFY(size <= 2 * diagonal, Stage::cli, ExitCode::usage,
                   "size " << size << " is larger than twice the model's bounding-box diagonal ("
                           << diagonal << " " << info.units << ")");
  // A regular tet of edge h has volume h^3 / (6 sqrt 2); refuse jobs beyond ~50M tets.
  const double tet_volume = size * size * size / (6 * std::sqrt(2.0));
  const double estimate = info.volume / tet_volume;
  constexpr double kMaxTets = 5e7;
  CURVEMESH_VERIFY(estimate <= kMaxTets, Stage::cli, ExitCode::usage,
                   "size " << size << " " << info.units << " would give about " << std::setprecision(3)
                           << estimate << " tetrahedra (limit " << kMaxTets << "); choose a larger --size");
  return size;
}

std::optional<Error> certification_error(const PipelineResult& result, bool allow_off_cad) {
  if (!result.quality) return std::nullopt;
  const QualityReport& q = *result.quality;
  std::ostringstream os;
  if (q.certified_invalid > 0 || q.undecided > 0) {
    os << "the curved mesh is not certified valid: " << q.certified_invalid << " invalid and " << q.undecided
       << " undecided of " << (q.certified_valid + q.certified_invalid + q.undecided) << " elements";
    return Error(Stage::quality, ExitCode::curving, os.str());
  }
  const int off_cad = result.curving      ? result.curving->report.relaxed_edges
                      : result.high_order ? result.high_order->report.relaxed_edges
                                          : 0;
  if (off_cad == 0 || allow_off_cad) return std::nullopt;
  os << "the curved mesh is certified, but " << off_cad << " boundary node(s) are off the CAD (up to "
     << (result.fidelity ? result.fidelity->max_node_distance_rel : 0.0)
     << " x diagonal): no valid curving put them there; --allow-partial writes such a mesh";
  return Error(Stage::curving, ExitCode::curving, os.str());
}

namespace {

// The final mesh's tets (their corners) into options.partitions parts.
void partition_stage(const PipelineOptions& options, PipelineResult* result, const Log& log) {
  if (options.partitions <= 1) return;
  Stopwatch watch;
  result->partition = result->curving ? io::partition_tets(result->curving->mesh.tets, options.partitions)
                                      : io::partition_tets(result->volume.tets, options.partitions);  // order p: its corners
  result->partition_seconds = watch.seconds();
  result->timings.total += result->partition_seconds;
  const io::TetPartition& p = *result->partition;
  const auto [fewest, most] = std::minmax_element(p.elements.begin(), p.elements.end());
  log.info("partition: " + std::to_string(p.count) + " partitions of " + std::to_string(*fewest) + " to " +
           std::to_string(*most) + " tetrahedra, " + std::to_string(p.interface_faces) + " interface faces [" +
           fixed(result->partition_seconds, 2) + " s]");
}

PipelineResult mesh_from_cad(const PipelineOptions& options, const Log& log) {
  Stopwatch total;
  const Deadline deadline = deadline_in(options.time_limit_seconds);
  PipelineResult result;
  result.input = options.input;
  StageTimings& t = result.timings;

  load_cad_stage(options, deadline, &result, log);
  const CadInfo& info = result.cad.info;
  result.size = resolve_size(options, info);
  if (!options.boundary_layer_faces.empty()) boundary_layer_faces(options.boundary_layer_faces, result.cad);  // fails early
  SurfaceOptions surface_options = options.surface;
  if (surface_options.size <= 0) surface_options.size = result.size;
  surface_options.min_size /= result.mesh_unit.scale_from_file;
  surface_options.deadline = deadline;
  surface_options.threads = options.threads;
  VolumeOptions volume_options = options.volume;
  volume_options.deadline = deadline;
  if (volume_options.max_volume <= 0)
    volume_options.max_volume = std::pow(result.size, 3) / (6 * std::sqrt(2.0));
  const auto solids_of_faces = all_face_solids(result.cad);
  // One attempt: surface, tets, curving (attempt_policy.h says how attempts follow each other).
  struct Attempt {
    SurfaceMesh surface;
    SurfaceQuality surface_quality;
    TetMesh volume;
    std::optional<CurvingResult> curving;  // order 2
    std::optional<HighOrderCurvingResult> high_order;  // orders 3, 4
    std::optional<BoundaryLayerReport> boundary_layer;
    Tags tet_layer, output_tet_group;
    CarriedEdges following;
    AttemptOutcome outcome;
  };
  AttemptThresholds thresholds;
  thresholds.max_attempts = 1 + std::max(0, options.curvature_retries);
  // Size points: the caller's, then those of every refinement (kept by every later attempt).
  std::vector<SizePoint> size_points = surface_options.size_points;
  std::optional<Attempt> best;
  for (int attempt = 0;; ++attempt) {
    result.attempts = attempt + 1;
    Attempt a;
    a.outcome.attempt = attempt;
    enter_stage(options, deadline, Stage::surface, ("attempt " + std::to_string(attempt + 1)).c_str());
    a.surface = timed(t.surface, [&] { return mesh_surface_without_self_intersections(result.cad, surface_options, size_points, log); });
    a.surface_quality = surface_quality(a.surface, nullptr);
    log.info("surface: " + std::to_string(a.surface.triangles.rows()) + " triangles, min angle " +
             fixed(a.surface_quality.min_angle_deg, 1) + " deg, " +
             fixed(a.surface_quality.pct_below_20deg, 2) + "% below 20 deg [" + fixed(t.surface, 2) + " s]");
    enter_stage(options, deadline, Stage::volume, "before TetGen");
    try {
      a.volume = timed(t.volume, [&] {
        if (options.boundary_layer_faces.empty()) return mesh_volume(a.surface, solids_of_faces, volume_options, log);
        TetMesh layered = mesh_with_boundary_layer(a.surface, solids_of_faces, options, volume_options, &result,
                                                   &a.following, log);
        a.boundary_layer = std::move(result.boundary_layer);
        a.tet_layer = std::move(result.tet_layer);
        a.output_tet_group = std::move(result.output_tet_group);
        return layered;
      });
    } catch (const Error& e) {
      // A surface refined for curving can be too fine for the layer's side faces: the earlier
      // attempt stays the result.
      if (!best || options.boundary_layer_faces.empty() || e.stage() != Stage::volume) throw;
      log.info("volume: attempt " + std::to_string(attempt + 1) + " takes no boundary layer (" + e.what() +
               "); keeping an earlier attempt");
      break;
    }
    log.info("volume: " + std::to_string(a.volume.vertices.rows()) + " vertices, " +
             std::to_string(a.volume.tets.rows()) + " tetrahedra [" + fixed(t.volume, 2) + " s]");
    std::vector<SizePoint> refinement;
    if (options.order == 2) {
      const CurvingOptions curving_options = attempt_curving_options(options, deadline);
      enter_stage(options, deadline, Stage::curving, "start");
      a.curving = timed(t.curving, [&] { return curve_onto_cad(a.volume, result.cad, curving_options, log, &a.following); });
      const CurvingReport& c = a.curving->report;
      refinement = take_curving_outcome(a.volume, result.cad, c, thresholds, &a.outcome);
      log.info("curving: " + std::to_string(c.iterations) + " iteration(s), " + stop_reason_name(c.stop_reason) +
               (c.repair_targets > 0 ? ", then the repair" : "") + "; " + std::to_string(c.relaxed_edges) +
               " boundary node(s) off the CAD, " + std::to_string(a.outcome.refinable_corners) +
               " face corner(s) to refine [" + fixed(t.curving, 2) + " s]");
    } else if (options.order >= 3) {
      CurvingOptions curving_options = attempt_curving_options(options, deadline);
      // The node-by-node repair after the loop takes over sooner at order p (each P3 solve costs
      // ~3x a P2 one; measured on wing_in_box: 17 iterations 132 s, the repair then 0.7 s).
      curving_options.slow_window = 3;
      enter_stage(options, deadline, Stage::curving, "start");
      a.high_order = timed(t.curving, [&] { return curve_onto_cad_order_p(a.volume, result.cad, options.order, curving_options, log); });
      const CurvingReport& c = a.high_order->report;
      refinement = take_curving_outcome(a.volume, result.cad, c, thresholds, &a.outcome);
      log.info("curving: order " + std::to_string(options.order) + ": " + std::to_string(c.relaxed_edges) +
               " boundary node(s) off the CAD, " + std::to_string(a.outcome.refinable_corners) +
               " face corner(s) to refine [" + fixed(t.curving, 2) + " s]");
    }
    const AttemptDecision decision = decide(a.outcome, thresholds);
    if (!best || better_attempt(a.outcome, best->outcome)) best = std::move(a);
    if (decision != AttemptDecision::refine_and_retry) break;
    log.info("curving: meshing the surface again, refined at " + std::to_string(refinement.size()) + " face corner(s)");
    size_points.insert(size_points.end(), refinement.begin(), refinement.end());
  }
  if (best->outcome.attempt + 1 < result.attempts)
    log.info("curving: keeping attempt " + std::to_string(best->outcome.attempt + 1) + " of " +
             std::to_string(result.attempts) + " (" + std::to_string(best->outcome.nodes_off_cad) +
             " boundary node(s) off the CAD)");
  result.kept_attempt = best->outcome.attempt + 1;
  result.surface = std::move(best->surface);
  result.surface_quality = best->surface_quality;
  result.volume = std::move(best->volume);
  result.curving = std::move(best->curving);
  result.high_order = std::move(best->high_order);
  result.boundary_layer = std::move(best->boundary_layer);
  result.tet_layer = std::move(best->tet_layer);
  result.output_tet_group = std::move(best->output_tet_group);
  if (options.order >= 2) optimize_and_certify(options, deadline, &result, log);
  t.total = total.seconds();
  return result;
}

}  // namespace

PipelineResult run_pipeline_unchecked(const PipelineOptions& options, const Log& log) {
  CURVEMESH_VERIFY(options.order >= 1 && options.order <= 4, Stage::cli, ExitCode::usage,
                   "--order must be 1, 2, 3 or 4, not " << options.order);
  CURVEMESH_VERIFY(options.order <= 2 || options.input_mesh.empty(), Stage::cli, ExitCode::usage,
                   "--order " << options.order << " runs on curvemesh's own meshes; --mesh takes orders 1 and 2");
  CURVEMESH_VERIFY(options.partitions >= 1, Stage::cli, ExitCode::usage,
                   "--partitions must be at least 1, not " << options.partitions);
  CURVEMESH_VERIFY(options.input_mesh.empty() || options.boundary_layer_faces.empty(), Stage::cli, ExitCode::usage,
                   "--bl-faces makes layers on a mesh of curvemesh's own; it cannot be combined with --mesh");
  CURVEMESH_VERIFY(options.boundary_layer_faces.empty() || options.boundary_layer.first_height > 0 ||
                       options.boundary_layer.thickness > 0,
                   Stage::cli, ExitCode::usage, "--bl-faces needs --bl-first or --bl-thickness");
  PipelineResult result = options.input_mesh.empty() ? mesh_from_cad(options, log) : run_pipeline_on_mesh(options, log);
  partition_stage(options, &result, log);
  return result;
}

PipelineResult run_pipeline(const PipelineOptions& options, const Log& log) {
  PipelineResult result = run_pipeline_unchecked(options, log);
  if (auto error = certification_error(result, options.curving.allow_partial)) throw *error;
  return result;
}

}  // namespace curvemesh
