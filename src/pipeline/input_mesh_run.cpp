// run_pipeline_on_mesh (input_mesh.h): the job on a linear mesh made elsewhere.
#include <vector>

#include "curvemesh/core/error.h"
#include "pipeline/input_mesh.h"
#include "pipeline/stages.h"

namespace curvemesh::pipeline_detail {
namespace {

// The boundary of `volume` as a SurfaceMesh of its own vertices (for the report's surface facts).
SurfaceMesh boundary_surface(const TetMesh& volume) {
  SurfaceMesh s;
  std::vector<int> index(static_cast<size_t>(volume.vertices.rows()), -1);
  std::vector<int> used;
  for (Eigen::Index f = 0; f < volume.boundary_triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      int& i = index[volume.boundary_triangles(f, k)];
      if (i < 0) i = static_cast<int>(used.size()), used.push_back(volume.boundary_triangles(f, k));
    }
  s.vertices.resize(static_cast<Eigen::Index>(used.size()), 3);
  for (size_t i = 0; i < used.size(); ++i) s.vertices.row(static_cast<Eigen::Index>(i)) = volume.vertices.row(used[i]);
  s.triangles.resize(volume.boundary_triangles.rows(), 3);
  for (Eigen::Index f = 0; f < s.triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) s.triangles(f, k) = index[volume.boundary_triangles(f, k)];
  s.triangle_face = volume.boundary_face;
  return s;
}

double mean_edge_length(const TetMesh& m) {
  double sum = 0;
  for (Eigen::Index t = 0; t < m.tets.rows(); ++t)
    for (const auto& e : kTetEdge) sum += (m.vertices.row(m.tets(t, e[0])) - m.vertices.row(m.tets(t, e[1]))).norm();
  return m.tets.rows() > 0 ? sum / (6.0 * static_cast<double>(m.tets.rows())) : 0;
}

// Reads and classifies options.input_mesh into result's volume (the volume stage).
void volume_from_input(const PipelineOptions& options, const Deadline& deadline, PipelineResult* result, const Log& log) {
  enter_stage(options, deadline, Stage::volume, "reading the input mesh");
  Stopwatch watch;
  const InputMesh in = read_input_mesh(options.input_mesh);
  ClassifiedMesh c = classify_input_mesh(in, result->cad, options.threads, log);
  result->timings.volume = watch.seconds();
  c.report.path = options.input_mesh;
  c.report.format = in.format;
  result->input_mesh = c.report;
  result->volume = std::move(c.mesh);
  result->output_tet_group = std::move(c.output_tet_group);
  result->output_triangle_group = std::move(c.output_triangle_group);
  result->output_region_names = in.region_names;
  result->output_face_names = in.face_names;
  result->surface = boundary_surface(result->volume);
  result->surface_quality = surface_quality(result->surface, nullptr);
  result->size = mean_edge_length(result->volume);
  log.info("volume: from " + options.input_mesh + " (" + in.format + "): " + std::to_string(result->volume.vertices.rows()) +
           " vertices, " + std::to_string(result->volume.tets.rows()) + " tetrahedra (" + std::to_string(in.prisms) +
           " prisms and " + std::to_string(in.pyramids) + " pyramids split) [" + fixed(result->timings.volume, 2) + " s]");
}

}  // namespace

PipelineResult run_pipeline_on_mesh(const PipelineOptions& options, const Log& log) {
  Stopwatch total;
  const Deadline deadline = deadline_in(options.time_limit_seconds);
  PipelineResult result;
  result.input = options.input;
  result.kept_attempt = result.attempts = 1;
  load_cad_stage(options, deadline, &result, log);
  volume_from_input(options, deadline, &result, log);
  if (options.order == 2) {
    // One attempt: an input mesh is not meshed again where curving holds nodes back.
    enter_stage(options, deadline, Stage::curving, "start");
    const CurvingOptions curving_options = attempt_curving_options(options, deadline);
    result.curving = timed(result.timings.curving, [&] { return curve_onto_cad(result.volume, result.cad, curving_options, log); });
    const CurvingReport& c = result.curving->report;
    log.info("curving: " + std::to_string(c.iterations) + " iteration(s), " + stop_reason_name(c.stop_reason) +
             (c.repair_targets > 0 ? ", then the repair" : "") + "; " + std::to_string(c.relaxed_edges) +
             " boundary node(s) held back off the CAD (an input mesh is not refined) [" +
             fixed(result.timings.curving, 2) + " s]");
    optimize_and_certify(options, deadline, &result, log);
  }
  result.timings.total = total.seconds();
  return result;
}

}  // namespace curvemesh::pipeline_detail
