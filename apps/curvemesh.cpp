// curvemesh: CAD (STEP/IGES) -> certified curved quadratic tetrahedral mesh.
//
// Sample runs:
//   curvemesh cad-samples/bracket.step -o bracket.msh
//   curvemesh part.step -o part.msh --size 5 --report part.json -v
//   curvemesh part.igs -o part.inp --order 2 --curve boundary-only --allow-partial
//   curvemesh part.step --mesh gmsh_linear.msh -o curved.msh    (curve a mesh made elsewhere)
//   curvemesh part.step -o part.msh --partitions 4              (Gmsh's partitioned MSH 4.1)
//
// Exit codes: 0 ok, 2 usage (also --partitions below 1, above the tet count, or without .msh/.vtu
// output), 3 input unreadable/missing/no closed solid/absurd scale or output not writable, 4 meshing
// failed (or --time-limit in cad/surface/volume), 5 curving failed or the curved mesh is not
// certified valid (or --time-limit in curving/quality).
// With --report, a failed run still writes the report, with an "error" object (stage, exit_code,
// message); the mesh file is written only when the mesh is certified.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "app_support.h"
#include "curvemesh/core/deadline.h"
#include "curvemesh/core/error.h"
#include "curvemesh/core/file_name.h"
#include "curvemesh/io/write_mesh.h"
#include "curvemesh/pipeline/pipeline.h"
#include "curvemesh/pipeline/report.h"
#include "curvemesh/pipeline/version.h"
#include "curvemesh/quality/histogram_svg.h"
#include "triangle_cli.h"

namespace cm = curvemesh;

namespace {

struct CliArguments {
  std::string output;
  std::string report;
  std::string plot;
  bool verbose = false;
  bool quiet = false;
  std::string msh_version = "4.1";
  bool binary = false;
  bool surface_only = false;
  int dim = 0;  // 0: 3 unless the faces are one plane (then 2)
  bool plane_stress = false;
};

// Fails early (before any meshing) on an output that cannot be written or has no writer.
void check_mesh_output(const std::string& path, int order) {
  const auto supported = cm::io::supported_extensions();
  const std::string ext = cm::lower_extension(path);
  CURVEMESH_VERIFY(order <= 2 || (ext != ".inp" && ext != ".unv"), cm::Stage::cli, cm::ExitCode::usage,
                   "--order " << order << " is written as .msh, .vtu or .mesh (" << ext
                              << " has no tetrahedron above 10 nodes)");
  if (std::find(supported.begin(), supported.end(), ext) == supported.end()) {
    std::string list;
    for (const auto& e : supported) list += (list.empty() ? "" : " ") + e;
    throw cm::Error(cm::Stage::cli, cm::ExitCode::usage,
                    "unsupported output extension '" + ext + "' (use one of: " + list + ")");
  }
  cm::app::check_writable(path, "output");
}

// Partitions go where a solver reads them: Gmsh's partitioned entities, or a VTU cell array.
void check_partitions(int partitions, const std::string& path) {
  CURVEMESH_VERIFY(partitions >= 1, cm::Stage::cli, cm::ExitCode::usage,
                   "--partitions must be at least 1, not " << partitions);
  const std::string ext = cm::lower_extension(path);
  CURVEMESH_VERIFY(partitions == 1 || ext == ".msh" || ext == ".vtu", cm::Stage::cli, cm::ExitCode::usage,
                   "--partitions needs .msh or .vtu output, not " << ext);
}

// A backstop of --time-limit for what the stages cannot check themselves (OpenCASCADE's reader runs
// as one call): past the limit plus a grace, the run ends with the time-limit error of the stage it
// is in, its report, and no mesh file (nothing is written while the watchdog can fire: finish()
// takes the lock before any output).
class Watchdog {
 public:
  Watchdog(double seconds, std::string report, std::string input)
      : report_(std::move(report)), input_(std::move(input)) {
    if (seconds <= 0) return;
    limit_ = cm::deadline_in(seconds);
    const double grace = 1 + 0.05 * seconds;
    const auto at = cm::deadline_in(seconds + grace).at;
    thread_ = std::thread([this, at] { watch(at); });
  }
  ~Watchdog() {
    finish();
    if (thread_.joinable()) thread_.join();
  }
  void enter(cm::Stage stage) { stage_ = static_cast<int>(stage); }
  cm::Stage stage() const { return static_cast<cm::Stage>(stage_.load()); }
  /// From here on the watchdog does not fire (the job is writing or has failed on its own).
  void finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    woken_.notify_all();
  }

 private:
  void watch(std::chrono::steady_clock::time_point at) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (woken_.wait_until(lock, at, [this] { return done_; })) return;
    const cm::Error error = cm::time_limit_error(limit_, stage(), "stopped from outside the stage");
    if (!report_.empty()) {
      try {
        cm::write_report(report_, cm::error_report_json(input_, error));
      } catch (const std::exception&) {
      }
    }
    std::fprintf(stderr, "curvemesh: error [%s]: %s\n", cm::stage_name(error.stage()), error.what());
    std::fflush(stderr);
    std::_Exit(static_cast<int>(error.code()));
  }

  std::string report_, input_;
  cm::Deadline limit_;
  std::atomic<int> stage_{static_cast<int>(cm::Stage::cad)};
  std::mutex mutex_;
  std::condition_variable woken_;
  bool done_ = false;
  std::thread thread_;
};

void print_timings(const cm::StageTimings& t) {
  std::fprintf(stderr,
               "timings [s]: cad %.3f, surface %.3f, volume %.3f, curving %.3f, optimize %.3f, quality %.3f, "
               "write %.3f, total %.3f\n",
               t.cad, t.surface, t.volume, t.curving, t.optimize, t.quality, t.write, t.total);
}

int run(int argc, char** argv) {
  CLI::App app{"curvemesh: CAD (STEP/IGES) to a certified curved quadratic tetrahedral mesh"};
  app.set_version_flag("--version", std::string("curvemesh ") + cm::kVersion);
  cm::PipelineOptions options;
  CliArguments cli;

  app.add_option("input", options.input, "STEP (.step/.stp) or IGES (.iges/.igs) file")->required();
  app.add_option("--mesh", options.input_mesh,
                 "curve this linear tet mesh of the input CAD (Gmsh .msh 2.2/4.1, Medit .mesh; in the CAD's unit) "
                 "instead of meshing it; prisms and pyramids are split into tets");
  app.add_option("-o,--output", cli.output, "output mesh: .msh .vtu .inp .unv .mesh")->required();
  auto* size = app.add_option("--size", options.size,
                               "target edge length in model units, or --units (default: 0.05 x bounding-box diagonal)");
  app.add_option("--relative-size", options.default_size_fraction,
                 "target edge length as a fraction of the bounding-box diagonal (default 0.05)")
      ->check(CLI::Range(1e-6, 2.0))
      ->excludes(size);
  app.add_option("--order", options.order,
                 "1: linear tets; 2: curved 10-node tets (default); 3, 4: curved 20/35-node tets (.msh .vtu .mesh; "
                 "with the repair and the optimiser, no surface retries at these orders yet)")
      ->check(CLI::IsMember({1, 2, 3, 4}));
  app.add_option("--report", cli.report, "write a JSON report of the run");
  app.add_option("--plot", cli.plot, "draw the scaled-Jacobian histogram (order 2): .svg, or .png (rsvg-convert)");
  app.add_option("--threads", options.threads, "worker threads (0 = all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  app.add_option("--time-limit", options.time_limit_seconds,
                 "stop any stage after this many seconds of wall time (exit 4, or 5 in curving/quality; 0 = none)")
      ->check(CLI::Range(0.0, 1e7));
  app.add_flag("-v,--verbose", cli.verbose, "show details and stage timings");
  app.add_flag("-q,--quiet", cli.quiet, "no progress messages");

  app.add_flag("--surface-only", cli.surface_only,
               "curved P2 triangles on the CAD faces only (open shells, sheets; a closed model: its boundary)");
  app.add_option("--dim", cli.dim, "2: a planar domain meshed with curved P2 triangles; 3: tets (default: 2 when a "
                                   "face-only model lies in one plane)")
      ->check(CLI::IsMember({2, 3}));
  app.add_flag("--plane-stress", cli.plane_stress, "2D .inp: CPS6 (plane stress) instead of CPE6 (plane strain)");
  auto* cad = app.add_option_group("CAD");
  auto* sew = cad->add_option("--sew-tolerance", options.cad.sew_tolerance_rel,
                               "sewing tolerance for face-only models, relative to the diagonal (default: 1e-6, "
                               "then 10x larger up to 1e-4 or the file's own uncertainty until the faces close)")
                  ->check(CLI::Range(0.0, 0.1));

  auto* surface = app.add_option_group("Surface");
  surface->add_option("--segments-per-circle", options.surface.segments_per_circle,
                      "curvature refinement: at least N segments per full circle (0 = off, default 8)")
      ->check(CLI::Range(0, 360));
  surface->add_option("--min-size", options.surface.min_size,
                      "smallest edge length of the curvature refinement (default size/20)");

  auto* layer = app.add_option_group("Boundary layer");
  options.boundary_layer.layers = 10;
  auto* bl_faces = layer->add_option("--bl-faces", options.boundary_layer_faces,
                                     "grow prism layers (split into tets) on these CAD faces: ids 3,5,7, solid:N (its "
                                     "outer faces) or all; 2D domains: quadrilateral layers (split into "
                                     "triangles) on these CAD edges (ids or all); needs --bl-first or --bl-thickness");
  layer->add_option("--bl-layers", options.boundary_layer.layers, "number of layers (default 10)")
      ->check(CLI::Range(1, 1000))
      ->needs(bl_faces);
  auto* bl_first = layer->add_option("--bl-first", options.boundary_layer.first_height,
                                     "height of the first layer, in --units")
                       ->check(CLI::PositiveNumber)
                       ->needs(bl_faces);
  layer->add_option("--bl-thickness", options.boundary_layer.thickness,
                    "total height of the layers instead of --bl-first, in --units")
      ->check(CLI::PositiveNumber)
      ->needs(bl_faces)
      ->excludes(bl_first);
  layer->add_option("--bl-growth", options.boundary_layer.growth, "ratio of consecutive layer heights (default 1.2)")
      ->check(CLI::Range(1.0, 10.0))
      ->needs(bl_faces);

  auto* curving = app.add_option_group("Curving");
  std::map<std::string, cm::CurveMode> modes{{"elastic", cm::CurveMode::elastic},
                                             {"boundary-only", cm::CurveMode::boundary_only}};
  curving->add_option("--curve", options.curving.mode, "elastic (default) or boundary-only (naive)")
      ->transform(CLI::CheckedTransformer(modes));
  std::map<std::string, cm::ThetaCriterion> criteria{{"paper", cm::ThetaCriterion::paper},
                                                     {"certified", cm::ThetaCriterion::certified}};
  curving->add_option("--theta", options.curving.criterion,
                      "step criterion: certified (Bezier det J coefficients, default) or paper (sub-tet volumes)")
      ->transform(CLI::CheckedTransformer(criteria));
  curving->add_option("--alpha", options.curving.alpha, "theta margin (default 0.9)")->check(CLI::Range(0.0, 1.0));
  curving->add_option("--max-iterations", options.curving.max_iterations, "elasticity solves at most; the repair takes over after them (default 10)")
      ->check(CLI::Range(1, 100000));
  curving->add_option("--band-layers", options.curving.band_layers,
                      "solve the elasticity on this many element layers around the moving boundary (0 = whole mesh)")
      ->check(CLI::Range(0, 1000));
  curving->add_option("--stiffen", options.curving.stiffen_factor,
                      "after a partial step, multiply the stiffness of the elements that limit it by F (default 4; "
                      "1 = off, the paper)")
      ->check(CLI::Range(1.0, 1e3));
  curving->add_option("--local-step-sweeps", options.curving.local_step_sweeps,
                      "after a partial step, improve the step at the free nodes of the limiting elements with N "
                      "sweeps of a local search (default 2; 0 = off, the paper)")
      ->check(CLI::Range(0, 100));
  curving->add_option("--face-corner-floor", options.curving.face_corner_floor,
                      "pull back boundary targets that would fold a boundary triangle's corner below this fraction "
                      "of its straight Jacobian (0 = never; such nodes then leave the CAD, and the report counts them)")
      ->check(CLI::Range(0.0, 1.0));
  curving->add_option("--curvature-retries", options.curvature_retries,
                      "if curving (the loop, then the repair) leaves boundary nodes off the CAD, mesh the surface "
                      "again refined at their face corners (not at CAD cusps), at most N times; the attempt with "
                      "the fewest nodes off the CAD is kept (default 2)")
      ->check(CLI::Range(0, 10));
  auto* optimize = app.add_option_group("Optimize");
  std::map<std::string, bool> optimize_modes{{"quality", true}, {"off", false}};
  optimize->add_option("--optimize", options.optimize,
                       "quality (default): raise the worst curved elements, keeping them certified and the boundary "
                       "on the CAD; off: the curving's mesh as is")
      ->transform(CLI::CheckedTransformer(optimize_modes));
  optimize->add_option("--target-quality", options.optimize_options.target,
                       "optimise the elements whose scaled-Jacobian bound is below this (default 0.5), and always the worst ones")
      ->check(CLI::Range(0.0, 1.0));
  curving->add_flag("--allow-partial", options.curving.allow_partial,
                    "keep a mesh whose boundary did not fully reach the CAD (still certified)");

  auto* output = app.add_option_group("Output");
  output->add_option("--msh-version", cli.msh_version, "MSH version for .msh: 4.1 (default) or 2.2")
      ->check(CLI::IsMember({"4.1", "2.2"}));
  output->add_flag("--binary", cli.binary, "binary MSH");
  output->add_option("--partitions", options.partitions,
                     "partition the mesh's tets into N parts with METIS (.msh: Gmsh's partitioned entities, "
                     ".vtu: a 'partition' cell array; other formats: error; N at most the tet count; default 1 = none)");
  output->add_option("--units", options.units,
                     "unit of the written mesh, and of --size and --min-size: file (the CAD file's, default), "
                     "mm, m or in")
      ->check(CLI::IsMember(cm::io::mesh_unit_names()));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : static_cast<int>(cm::ExitCode::usage);
  }

  options.cad.sew_retries = sew->count() == 0;  // a given tolerance is the only one tried
  cm::Log log;
  log.level = cli.quiet ? cm::LogLevel::quiet : (cli.verbose ? cm::LogLevel::verbose : cm::LogLevel::info);
  check_mesh_output(cli.output, options.order);
  check_partitions(options.partitions, cli.output);
  if (!cli.report.empty()) cm::app::check_writable(cli.report, "report");
  std::string plot_converter;
  if (!cli.plot.empty()) {
    options.histogram_before_optimize = true;
    plot_converter = cm::app::check_plot_path(cli.plot);
    cm::app::check_writable(cli.plot, "plot");
  }

  const cm::app::TriangleCli triangle_cli{cli.output, cli.report, cli.msh_version, cli.binary, cli.plane_stress};
  CURVEMESH_VERIFY(!(cli.surface_only && cli.dim == 2), cm::Stage::cli, cm::ExitCode::usage,
                   "--surface-only and --dim 2 exclude each other");
  if (cli.surface_only || cli.dim == 2)
    return cm::app::run_triangle_mode(options, cli.surface_only ? cm::TriangleMode::surface : cm::TriangleMode::planar,
                                      triangle_cli, log);
  cm::PipelineResult result;
  Watchdog watchdog(options.time_limit_seconds, cli.report, options.input);
  options.on_stage = [&watchdog](cm::Stage stage) { watchdog.enter(stage); };
  try {
    result = cm::run_pipeline_unchecked(options, log);
    watchdog.finish();
  } catch (const cm::Error& e) {
    watchdog.finish();
    if (cli.dim == 0 && cm::app::is_planar_domain(options, e, log)) {
      log.info("cad: the faces lie in one plane: meshing a 2D domain (--dim 3 refuses it)");
      return cm::app::run_triangle_mode(options, cm::TriangleMode::planar, triangle_cli, log);
    }
    if (!cli.report.empty()) cm::write_report(cli.report, cm::error_report_json(options.input, e));
    throw;
  } catch (const std::exception& e) {  // e.g. out of memory: still one message and the report's error
    watchdog.finish();
    const bool oom = dynamic_cast<const std::bad_alloc*>(&e) != nullptr;
    const cm::Error error(watchdog.stage(), cm::ExitCode::meshing, oom ? "out of memory" : e.what());
    if (!cli.report.empty()) cm::write_report(cli.report, cm::error_report_json(options.input, error));
    throw error;
  }
  const auto uncertified = cm::certification_error(result, options.curving.allow_partial);
  if (!uncertified) {
    cm::io::WriteOptions write_options;
    write_options.msh.version = cli.msh_version == "2.2" ? cm::io::MshVersion::v22 : cm::io::MshVersion::v41;
    write_options.msh.binary = cli.binary;
    write_options.scale = result.mesh_unit.scale_from_file;
    cm::Stopwatch watch;
    cm::io::write_mesh(cli.output, cm::output_mesh_data(result), write_options);
    result.timings.write = watch.seconds();
    result.timings.total += result.timings.write;
    log.info("write: " + cli.output + " (in " + result.mesh_unit.name + ")");
  }
  if (!cli.plot.empty() && result.quality) {
    const std::string title = "Scaled Jacobian: " + std::filesystem::path(options.input).filename().string();
    const cm::Histogram* before = result.histogram_before_optimize ? &*result.histogram_before_optimize : nullptr;
    cm::app::write_plot(cli.plot, cm::histogram_svg(result.quality->histogram, title, {}, before), plot_converter);
    log.info("plot: " + cli.plot);
  }
  if (!cli.report.empty()) {
    nlohmann::json report = cm::report_json(result, uncertified ? "" : cli.output);
    if (uncertified) report["error"] = cm::error_json(*uncertified);
    cm::write_report(cli.report, report);
  }
  if (cli.verbose) print_timings(result.timings);
  if (uncertified) throw *uncertified;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const cm::Error& e) {
    std::fprintf(stderr, "curvemesh: error [%s]: %s\n", cm::stage_name(e.stage()), e.what());
    return static_cast<int>(e.code());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "curvemesh: error: out of memory\n");
    return static_cast<int>(cm::ExitCode::meshing);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "curvemesh: error: %s\n", e.what());
    return static_cast<int>(cm::ExitCode::meshing);
  }
}
