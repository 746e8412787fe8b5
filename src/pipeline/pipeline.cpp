#include "curvemesh/pipeline/pipeline.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/curving/targets.h"

namespace curvemesh {
namespace {

std::string fixed(double value, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << value;
  return os.str();
}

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

// Runs `stage` and adds its wall time to `seconds`.
template <typename Fn>
auto timed(double& seconds, Fn&& stage) {
  Stopwatch watch;
  auto value = stage();
  seconds += watch.seconds();
  return value;
}

// Curves `volume` onto the CAD: targets at the parametric mid-nodes first. When that converges but
// holds boundary edges back at folded or thin corners, the targets of the folded triangles, then of
// the folded and thin ones (ratio <= face_corner_floor), are slid along the CAD
// (slide_folding_targets) and the mesh is curved again each time; the result that converges
// holding the fewest edges back is taken. Neither is always better (measured at 0.1-0.15 x
// diagonal: folded-only puts solid56 and wing_fuselage on the CAD, with thin ones too they keep
// edges back; t20 is the reverse). Sliding is not the first try because it slows the loop on some
// meshes (hammer's first attempt was then limited elsewhere and its retry failed; boxed_sphere's
// second attempt went from converged to slow). Boundary-only curving (the naive baseline) is not slid.
// A slid curving gets at most max(kSlidIterations, 2 x the plain one's) iterations: the slid ones
// that were taken converged in 1 to 13 iterations on the corpus; m6's two slid ones ran to the 50
// allowed at theta ~ 0.1 (45 s each) and were not taken.
constexpr int kSlidIterations = 20;

CurvingResult curve_onto_cad(const TetMesh& volume, const CadModel& cad, const CurvingOptions& options,
                             const Log& log) {
  const BoundaryTargets targets = compute_boundary_targets(volume, cad, log);
  CurvingResult best = curve_mesh(volume, targets, options, log);
  if (!best.report.converged || options.mode != CurveMode::elastic) return best;
  for (const double below : {0.0, options.face_corner_floor}) {
    if (best.report.relaxed_edges == 0) break;
    BoundaryTargets slid = targets;
    SlideOptions slide;
    slide.threads = options.threads;
    slide.below = below;
    const SlideStats stats = slide_folding_targets(volume, cad, slide, &slid);
    if (below > 0 && stats.thin_before == 0) continue;  // the same slide as folded-only
    log.info("curving: " + std::to_string(best.report.relaxed_edges) + " edge(s) held back; " +
             std::to_string(stats.folded_before) + " curved boundary triangle(s) fold" +
             (below > 0 ? " and " + std::to_string(stats.thin_before) + " are thin" : std::string()) +
             " at the parametric mid-nodes, " + std::to_string(stats.slid) + " mid-node(s) slid along the CAD, " +
             std::to_string(stats.folded_after) + " triangle(s) still fold" + (stats.slid > 0 ? "; curving again" : ""));
    if (stats.slid == 0) continue;
    CurvingOptions again = options;
    again.allow_partial = true;
    again.max_iterations = std::min(options.max_iterations, std::max(kSlidIterations, 2 * best.report.iterations));
    CurvingResult result = curve_mesh(volume, slid, again, log);
    if (result.report.converged && result.report.relaxed_edges < best.report.relaxed_edges) {
      result.report.slid_targets = stats.slid;
      best = std::move(result);
      continue;
    }
    log.info("curving: with these slid mid-nodes " +
             (result.report.converged ? std::to_string(result.report.relaxed_edges) + " edge(s) held back"
                                      : "it did not converge (" + std::string(stop_reason_name(result.report.stop_reason)) + ")") +
             "; not taken");
  }
  return best;
}

// An attempt that can still be retried gets at most this many curving iterations: every curving
// of the corpus that converged took at most 11 (default and coarse sizes, session 5), while
// hammer's first attempt ran all 50 (20 s) before its retry converged in 1.
constexpr int kRetryableIterations = 25;

// Folded face corners (curving held their edges back) that a finer surface can remove: every one
// but those at a CAD vertex where two of the face's curves meet at less than kCuspAngleDeg, which
// fold at any size. Each gets a size point of half its shortest boundary edge.
constexpr double kCuspAngleDeg = 5;

std::vector<SizePoint> refinement_at_folded_corners(const TetMesh& volume, const CadModel& cad,
                                                    const CurvingReport& curving) {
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
        cusp = cusp || (vertex == volume.vertex_on.entity(v) && face_corner_angle_deg(cad, face, vertex) < kCuspAngleDeg);
      if (cusp) continue;
    }
    if (std::isfinite(shortest[v])) points.push_back({volume.vertices.row(v).transpose(), 0.5 * shortest[v]});
  }
  return points;
}

// Size points at the corners of the element that limited the last curving step: a quarter of its
// shortest edge (measured on hammer_45f: the loop crawled at theta ~ 0.1 on a tet spanning two
// ridge curves at a CAD vertex; refined there it converges).
std::vector<SizePoint> refinement_at_limiting_element(const TetMesh& volume, int element) {
  if (element < 0 || element >= volume.tets.rows()) return {};
  double shortest = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
      shortest = std::min(shortest, (volume.vertices.row(volume.tets(element, a)) -
                                     volume.vertices.row(volume.tets(element, b))).norm());
  std::vector<SizePoint> points;
  for (int k = 0; k < 4; ++k) points.push_back({volume.vertices.row(volume.tets(element, k)).transpose(), 0.25 * shortest});
  return points;
}

// mesh_surface with size points `kept` + `extra`, then, while some triangles intersect others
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

// Tells options.on_stage that `stage` starts, after checking the deadline.
void enter_stage(const PipelineOptions& options, const Deadline& deadline, Stage stage, const char* where) {
  check_deadline(deadline, stage, where);
  if (options.on_stage) options.on_stage(stage);
}

SurfaceMesh mesh_surface_without_self_intersections(const CadModel& cad, SurfaceOptions options,
                                                    std::vector<SizePoint>& kept, const std::vector<SizePoint>& extra,
                                                    const Log& log) {
  for (int fix = 0;; ++fix) {
    options.size_points = kept;
    options.size_points.insert(options.size_points.end(), extra.begin(), extra.end());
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

std::optional<Error> certification_error(const PipelineResult& result) {
  if (!result.quality) return std::nullopt;
  const QualityReport& q = *result.quality;
  if (q.certified_invalid == 0 && q.undecided == 0) return std::nullopt;
  std::ostringstream os;
  os << "the curved mesh is not certified valid: " << q.certified_invalid << " invalid and " << q.undecided
     << " undecided of " << (q.certified_valid + q.certified_invalid + q.undecided) << " elements";
  return Error(Stage::quality, ExitCode::curving, os.str());
}

PipelineResult run_pipeline_unchecked(const PipelineOptions& options, const Log& log) {
  CURVEMESH_VERIFY(options.order == 1 || options.order == 2, Stage::cli, ExitCode::usage,
                   "--order must be 1 or 2, not " << options.order);
  Stopwatch total;
  const Deadline deadline = deadline_in(options.time_limit_seconds);
  PipelineResult result;
  result.input = options.input;
  StageTimings& t = result.timings;

  enter_stage(options, deadline, Stage::cad, "start");
  CadOptions cad_options = options.cad;
  cad_options.deadline = deadline;
  result.cad = timed(t.cad, [&] { return load_cad(options.input, cad_options, log); });
  check_deadline(deadline, Stage::cad, "after loading");
  const CadInfo& info = result.cad.info;
  log.info("cad: " + std::to_string(info.solids) + " solid(s), " + std::to_string(info.faces) + " faces, " +
           std::to_string(info.edges) + " edges, units " + info.units + ", diagonal " +
           fixed(info.bbox_diagonal, 4) + (info.sewn ? " (sewn)" : "") + " [" + fixed(t.cad, 2) + " s]");

  result.mesh_unit = io::mesh_unit(options.units, info.units, info.unit_in_meters);
  result.size = resolve_size(options, info);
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
  // The last converged attempt with held-back edges, kept while a locally refined one is tried.
  struct Attempt {
    SurfaceMesh surface;
    SurfaceQuality surface_quality;
    TetMesh volume;
    CurvingResult curving;
    int segments_per_circle = 0, attempts = 0;
  };
  std::optional<Attempt> kept;
  // Size points: the caller's, at folded corners and at self-intersections, kept by every later
  // attempt; and those at the element that limited the step, for the next attempt only.
  std::vector<SizePoint> kept_points = surface_options.size_points, retry_points;
  for (int attempt = 0;; ++attempt) {
    result.attempts = attempt + 1;
    result.segments_per_circle = surface_options.segments_per_circle;
    enter_stage(options, deadline, Stage::surface, ("attempt " + std::to_string(attempt + 1)).c_str());
    result.surface = timed(t.surface, [&] {
      return mesh_surface_without_self_intersections(result.cad, surface_options, kept_points, retry_points, log);
    });
    result.surface_quality = surface_quality(result.surface, nullptr);
    log.info("surface: " + std::to_string(result.surface.triangles.rows()) + " triangles, min angle " +
             fixed(result.surface_quality.min_angle_deg, 1) + " deg, " +
             fixed(result.surface_quality.pct_below_20deg, 2) + "% below 20 deg [" + fixed(t.surface, 2) + " s]");
    enter_stage(options, deadline, Stage::volume, "before TetGen");
    result.volume = timed(t.volume, [&] { return mesh_volume(result.surface, solids_of_faces, volume_options, log); });
    log.info("volume: " + std::to_string(result.volume.vertices.rows()) + " vertices, " +
             std::to_string(result.volume.tets.rows()) + " tetrahedra [" + fixed(t.volume, 2) + " s]");
    if (options.order != 2) break;
    const bool can_retry = attempt < options.curvature_retries && surface_options.segments_per_circle > 0;
    CurvingOptions curving_options = options.curving;
    curving_options.threads = options.threads;
    curving_options.deadline = deadline;
    if (can_retry || kept) {  // a failed attempt is retried, or falls back to the kept one
      curving_options.slow_window = 10;
      curving_options.allow_partial = true;
    }
    if (can_retry) curving_options.max_iterations = std::min(curving_options.max_iterations, kRetryableIterations);
    enter_stage(options, deadline, Stage::curving, "start");
    result.curving = timed(t.curving, [&] { return curve_onto_cad(result.volume, result.cad, curving_options, log); });
    const CurvingReport& c = result.curving->report;
    if (kept && (!c.converged || c.relaxed_edges >= kept->curving.report.relaxed_edges)) {
      log.info("curving: the locally refined attempt " +
               (c.converged ? "holds back " + std::to_string(c.relaxed_edges) + " edge(s)" : "did not converge (" + std::string(stop_reason_name(c.stop_reason)) + ")") +
               "; keeping attempt " + std::to_string(kept->attempts) + " (" +
               std::to_string(kept->curving.report.relaxed_edges) + " held back)");
      result.surface = std::move(kept->surface);
      result.surface_quality = kept->surface_quality;
      result.volume = std::move(kept->volume);
      result.curving = std::move(kept->curving);
      result.segments_per_circle = kept->segments_per_circle;
      result.attempts = kept->attempts;
      break;
    }
    if (!c.converged && can_retry) {
      const int finer = static_cast<int>(std::ceil(1.5 * surface_options.segments_per_circle));
      // Only the first retry refines at the limiting element; a second one tries the finer
      // curvature sizing alone (measured: block_533f converges at 18 segments per circle, but not
      // with the size points of both earlier attempts).
      retry_points =
          attempt == 0 ? refinement_at_limiting_element(result.volume, c.limiting_element) : std::vector<SizePoint>{};
      log.info("curving: did not converge (" + std::string(stop_reason_name(c.stop_reason)) + ") with " +
               std::to_string(surface_options.segments_per_circle) + " segments per circle; meshing again with " +
               std::to_string(finer) + (retry_points.empty() ? "" : ", refined at the element that limited the step"));
      surface_options.segments_per_circle = finer;
      continue;
    }
    log.info("curving: " + std::to_string(c.iterations) + " iteration(s), " + stop_reason_name(c.stop_reason) +
             ", boundary gap " + fixed(c.boundary_gap_rel, 15) + " x diagonal [" + fixed(t.curving, 2) + " s]");
    if (c.converged && attempt < options.curvature_retries) {
      const std::vector<SizePoint> points = refinement_at_folded_corners(result.volume, result.cad, c);
      if (!points.empty()) {
        log.info("curving: " + std::to_string(points.size()) + " folded face corner(s) not at a CAD cusp; meshing "
                 "again, refined there");
        kept = Attempt{result.surface, result.surface_quality, result.volume, *result.curving,
                       result.segments_per_circle, result.attempts};
        kept_points.insert(kept_points.end(), points.begin(), points.end());
        continue;
      }
    }
    break;
  }

  if (options.order == 2 && options.optimize) {
    if (options.histogram_before_optimize) {
      CertifyOptions certify_options = options.certify;
      certify_options.threads = options.threads;
      result.histogram_before_optimize = timed(t.quality, [&] {
        return quality_report(certify(result.curving->mesh.nodes, result.curving->mesh.tets, certify_options)).histogram;
      });
    }
    OptimizeOptions optimize_options = options.optimize_options;
    optimize_options.threads = options.threads;
    optimize_options.deadline = deadline;
    enter_stage(options, deadline, Stage::optimize, "start");
    result.optimization = timed(t.optimize, [&] {
      return optimize_quality(result.cad, result.curving->report.relaxed_nodes, optimize_options,
                              &result.curving->mesh, log);
    });
    const OptimizeReport& o = *result.optimization;
    log.info("optimize: " + std::to_string(o.bad_elements) + " element(s) below " + fixed(o.threshold, 2) +
             " in " + std::to_string(o.patches) + " patch(es), " + std::to_string(o.moved_nodes) +
             " node(s) moved; worst coefficient quality " + fixed(o.min_quality_before, 4) + " -> " +
             fixed(o.min_quality_after, 4) + " [" + fixed(t.optimize, 2) + " s]");
  }
  if (options.order == 2) {
    CertifyOptions certify_options = options.certify;
    certify_options.threads = options.threads;
    certify_options.deadline = deadline;
    enter_stage(options, deadline, Stage::quality, "certification");
    result.certification = timed(t.quality, [&] {
      return certify(result.curving->mesh.nodes, result.curving->mesh.tets, certify_options);
    });
    result.quality = quality_report(*result.certification);
    FidelityOptions fidelity_options = options.fidelity;
    fidelity_options.threads = options.threads;
    check_deadline(deadline, Stage::quality, "distance to the CAD");
    result.fidelity = timed(t.quality, [&] { return geometric_fidelity(result.cad, result.curving->mesh, fidelity_options); });
    log.info("quality: " + summary_line(*result.quality) + " [" + fixed(t.quality, 2) + " s]");
    log.info("geometry: boundary nodes within " + fixed(result.fidelity->max_node_distance_rel * 1e9, 3) +
             "e-9 x diagonal of the CAD; curved faces deviate " + fixed(result.fidelity->max_curved_deviation_rel, 6) +
             " x diagonal (straight: " + fixed(result.fidelity->max_straight_deviation_rel, 6) + ")");
    const FidelityReport& f = *result.fidelity;
    if (f.worst_triangle >= 0) log.verbose(triangle_line("largest curved deviation", result.curving->mesh, f, f.worst_triangle));
    const int worst_ratio = worst_ratio_triangle(f, result.cad.info.bbox_diagonal);
    if (worst_ratio >= 0) log.verbose(triangle_line("largest curved/straight ratio", result.curving->mesh, f, worst_ratio));
  }
  t.total = total.seconds();
  return result;
}

PipelineResult run_pipeline(const PipelineOptions& options, const Log& log) {
  PipelineResult result = run_pipeline_unchecked(options, log);
  if (auto error = certification_error(result)) throw *error;
  return result;
}

}  // namespace curvemesh
