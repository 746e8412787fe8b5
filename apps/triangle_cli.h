// The CLI's curved triangle modes: --surface-only and 2D domains (pipeline/surface_run.h).
#pragma once

#include <string>

#include "curvemesh/core/error.h"
#include "curvemesh/core/log.h"
#include "curvemesh/pipeline/pipeline.h"
#include "curvemesh/pipeline/surface_run.h"

namespace curvemesh::app {

struct TriangleCli {
  std::string output, report;
  std::string msh_version = "4.1";
  bool binary = false;
  bool plane_stress = false;  // --plane-stress: CPS6 instead of CPE6 in a 2D .inp
};

/// Meshes, certifies, writes the mesh (only when certified) and the report; returns the exit code
/// (0), or throws Error like the volume path (exit 5 when not certified, after the report).
int run_triangle_mode(const PipelineOptions& options, TriangleMode mode, const TriangleCli& cli, const Log& log);

/// The 2D domain a face-only model without a closed solid may be: whether `error` is load_cad's
/// "no closed solid" and the file's faces all lie in one plane.
bool is_planar_domain(const PipelineOptions& options, const Error& error, const Log& log);

}  // namespace curvemesh::app
