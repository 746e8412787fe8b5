#include "triangle_cli.h"

#include "curvemesh/io/tri_mesh_write.h"
#include "curvemesh/pipeline/report.h"

namespace curvemesh::app {

int run_triangle_mode(const PipelineOptions& options, TriangleMode mode, const TriangleCli& cli, const Log& log) {
  CURVEMESH_VERIFY(options.order == 2, Stage::cli, ExitCode::usage,
                   "--surface-only and 2D domains make curved P2 triangles: --order must be 2");
  CURVEMESH_VERIFY(options.partitions == 1 && options.input_mesh.empty(), Stage::cli, ExitCode::usage,
                   "--partitions and --mesh are for tet meshes, not with --surface-only or 2D domains");
  CURVEMESH_VERIFY(options.boundary_layer_faces.empty() || options.boundary_layer.first_height > 0 ||
                       options.boundary_layer.thickness > 0,
                   Stage::cli, ExitCode::usage, "--bl-faces needs --bl-first or --bl-thickness");
  SurfaceRunResult result;
  try {
    result = run_triangle_pipeline(options, mode, log);
  } catch (const Error& e) {
    if (!cli.report.empty()) write_report(cli.report, error_report_json(options.input, e));
    throw;
  }
  const auto uncertified = triangle_certification_error(result);
  if (!uncertified) {
    io::TriWriteOptions write;
    write.msh_version = cli.msh_version == "2.2" ? io::MshVersion::v22 : io::MshVersion::v41;
    write.plane_stress = cli.plane_stress;
    write.binary = cli.binary;
    write.scale = result.mesh_unit.scale_from_file;
    io::write_tri_mesh(cli.output, result.mesh, write);
    log.info("write: " + cli.output + " (in " + result.mesh_unit.name + ")");
  }
  if (!cli.report.empty()) {
    nlohmann::json report = triangle_report_json(result, uncertified ? "" : cli.output);
    if (uncertified) report["error"] = error_json(*uncertified);
    write_report(cli.report, report);
  }
  if (uncertified) throw *uncertified;
  return 0;
}

bool is_planar_domain(const PipelineOptions& options, const Error& error, const Log& log) {
  if (error.stage() != Stage::cad || error.code() != ExitCode::input ||
      std::string(error.what()).find("no closed solid") == std::string::npos)
    return false;
  CadOptions cad_options = options.cad;
  cad_options.surface_only = true;
  cad_options.deadline = deadline_in(options.time_limit_seconds);
  Log quiet;
  quiet.level = LogLevel::quiet;
  try {
    return coplanar_faces(load_cad(options.input, cad_options, quiet));
  } catch (const Error&) {
    return false;
  }
}

}  // namespace curvemesh::app
