// pipeline: the whole job, CAD file -> certified curved mesh, as one function over the stages
//   cad (load_cad) -> surface (mesh_surface) -> volume (mesh_volume)
//   -> curving (compute_boundary_targets, curve_mesh) -> quality (certify) ; then write.
// With PipelineOptions::input_mesh, a linear mesh made elsewhere, classified on the CAD
// (src/pipeline/input_mesh*.cpp, classify_*.cpp), replaces surface and volume.
// Each stage stays a plain function of its own module; this file only chains them, times them and
// collects the facts that go into the report.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/error.h"
#include "curvemesh/core/log.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/curving/curving.h"
#include "curvemesh/curving/curving_order_p.h"
#include "curvemesh/io/partition.h"
#include "curvemesh/io/units.h"
#include "curvemesh/io/volume_mesh_data.h"
#include "curvemesh/optimize/optimize.h"
#include "curvemesh/quality/certify.h"
#include "curvemesh/quality/fidelity.h"
#include "curvemesh/quality/report.h"
#include "curvemesh/quality/worst_element.h"
#include "curvemesh/surface/surface.h"
#include "curvemesh/volume/boundary_layer.h"
#include "curvemesh/volume/volume.h"

namespace curvemesh {

/// Options of the whole job. Lengths (size, surface.min_size) are in the unit of `units`, the
/// model's by default.
struct PipelineOptions {
  std::string input;                   // STEP or IGES path
  /// A linear tet mesh made elsewhere from `input` (Gmsh .msh 2.2/4.1, Medit .mesh), in the CAD
  /// file's unit: it replaces the surface and volume stages (input_mesh.cpp). Empty: TetGen's.
  std::string input_mesh;
  /// Target edge length; 0 = default_size_fraction * bbox diagonal.
  double size = 0;
  double default_size_fraction = 0.05;
  /// 1: linear mesh only; 2: curved P2 mesh (certified); 3, 4: curved P3 / P4 mesh (certified, with
  /// the repair and the optimiser; no surface retries yet)
  int order = 2;
  int threads = 0;                     // 0 = hardware concurrency (results do not depend on it)
  /// Unit of the written mesh and of size, surface.min_size: "file" (the CAD file's), "mm", "m" or
  /// "in" (io/units.h). The job runs in the file's unit, and so do the meshes of the result.
  std::string units = "file";
  CadOptions cad;
  SurfaceOptions surface;              // size/min_size are filled from `size` when 0
  VolumeOptions volume;                // max_volume is filled from `size` when 0
  /// Boundary layers (the CLI's --bl-*): the faces as "all", "solid:N" or ids "3,5" (empty: no
  /// layers); boundary_layer.faces is filled from it once the CAD is loaded. Lengths in `units`.
  std::string boundary_layer_faces;
  BoundaryLayerOptions boundary_layer;
  /// The elastic loop stops after 10 iterations: the repair takes over from there. Measured
  /// against 25 (with a stop once the gap had not halved in 10), on the only corpus files that took
  /// more than 10 (session 11): block_533f min S_J 0.487 -> 0.500 with 20 elasticity solves
  /// instead of 50 over its two attempts, boxed_sphere 0.493 -> 0.502, hammer 0.443 -> 0.420 (25 ->
  /// 10 solves). Every other file is unchanged.
  CurvingOptions curving = [] {
    CurvingOptions o;
    o.max_iterations = 10;
    return o;
  }();
  /// Surface re-meshes refined where curving left boundary nodes off the CAD (attempt_policy.h).
  int curvature_retries = 2;
  /// Quality optimisation of the curved mesh (optimize/optimize.h); off: the curving's mesh as is.
  bool optimize = true;
  OptimizeOptions optimize_options;
  /// Also certify the curved mesh before optimisation, for its histogram (the CLI's --plot).
  bool histogram_before_optimize = false;
  /// Wall-clock bound of the job in seconds (0 = none), from the start of run_pipeline: the stages
  /// check it in their loops and TetGen's process is killed at it. Past it the job throws
  /// Error(stage, 4 for cad/surface/volume, 5 for curving/quality) naming the stage.
  double time_limit_seconds = 0;
  /// Called with each stage as it starts (e.g. to name it when the CAD reader overruns the limit).
  std::function<void(Stage)> on_stage;
  CertifyOptions certify;
  FidelityOptions fidelity;
  /// Partitions of the final mesh's tets (METIS, io/partition.h); 1: none. More than the mesh's
  /// tets: Error(Stage::io, ExitCode::usage) after meshing; below 1: Error(Stage::cli, usage).
  int partitions = 1;
};

/// Wall-clock seconds per stage.
struct StageTimings {
  double cad = 0, surface = 0, volume = 0, curving = 0, optimize = 0, quality = 0, write = 0, total = 0;
  /// The parts of `quality`: the final certification, and the distances to the CAD (fidelity).
  double quality_certify = 0, quality_fidelity = 0;
};

/// How a mesh made elsewhere (PipelineOptions::input_mesh) was put on the CAD.
struct InputMeshReport {
  std::string path, format;
  long long input_tets = 0, prisms = 0, pyramids = 0;  // tets = input_tets + 3 prisms + 2 pyramids
  long long boundary_triangles = 0;
  long long triangles_by_tag = 0;         // on the CAD face their own entity tag names (checked)
  long long triangles_by_projection = 0;  // found by projection (no tag, or the tag did not fit)
  long long nodes_on_vertices = 0, nodes_on_edges = 0, nodes_on_faces = 0;
  /// Largest distance a boundary node moved onto its CAD entity, over its local edge length.
  double max_snap_rel = 0;
};

/// The boundary layer made (PipelineOptions::boundary_layer_faces). Lengths in model units.
struct BoundaryLayerReport {
  std::vector<int> faces;
  int layers = 0;
  double growth = 0, first_height = 0, thickness = 0;  // asked (first_height x growth^k sums to thickness)
  long long columns = 0, side_columns = 0, prisms = 0, layer_tets = 0, core_tets = 0;
  long long lowered_columns = 0;                    // columns below the asked thickness
  double min_thickness = 0, median_thickness = 0, max_thickness = 0;  // per column, measured base to top
  /// Per column, the mean length of its base's edges on layered faces over its first layer's height.
  double min_first_aspect = 0, median_first_aspect = 0;
  std::vector<LayerShrink> shrunk;                  // where columns were lowered, and why
  int region = 0;                                   // the output volume group of the layer's tets
};

/// Everything the job produced.
struct PipelineResult {
  std::string input;
  double size = 0;                     // the edge length used
  io::MeshUnit mesh_unit;              // the unit the mesh is written in (options.units)
  CadModel cad;
  SurfaceMesh surface;
  SurfaceQuality surface_quality;
  int kept_attempt = 0;                // which attempt (1-based) the result is
  int attempts = 1;                    // surface -> volume -> curving runs (1 + retries used)
  TetMesh volume;
  std::optional<CurvingResult> curving;          // order 2 only; its mesh is the optimised one
  std::optional<HighOrderCurvingResult> high_order;  // orders 3 and 4
  std::optional<OptimizeReport> optimization;    // order 2 with optimize only
  std::optional<Histogram> histogram_before_optimize;  // with options.histogram_before_optimize
  std::optional<CertificationResult> certification;
  std::optional<QualityReport> quality;
  std::optional<FidelityReport> fidelity;        // boundary nodes and faces against the CAD
  std::optional<WorstElement> worst_element;     // where the smallest scaled Jacobian is
  std::optional<InputMeshReport> input_mesh;     // with options.input_mesh
  std::optional<io::TetPartition> partition;     // with options.partitions > 1
  double partition_seconds = 0;                  // its wall time (also in timings.total)
  std::optional<BoundaryLayerReport> boundary_layer;  // with options.boundary_layer_faces
  /// With a boundary layer: per tet of volume, its layer (1..layers) or 0 in the core.
  Tags tet_layer;
  /// With options.input_mesh: the input's groups, per tet and per boundary triangle (the input's
  /// tag where it lists the triangle, else the CAD face id), for the writers. With a boundary layer:
  /// per tet, its solid, or BoundaryLayerReport::region for the layer's tets. Empty otherwise.
  Tags output_tet_group, output_triangle_group;
  /// Group names by tag for the writers: with options.input_mesh the input's MSH physical names,
  /// with a boundary layer "boundary_layer" for its region; else empty (solid_<id>, face_<id>).
  std::map<int, std::string> output_region_names, output_face_names;
  StageTimings timings;
};

/// The edge length the job uses for `options` on a model whose facts are `info`; checks that it is
/// neither absurdly small nor large (Error(Stage::cli, ExitCode::usage) with the estimate).
double resolve_size(const PipelineOptions& options, const CadInfo& info);

/// Runs cad -> surface -> volume, and for order 2 curving -> quality, then partitions the final mesh
/// with options.partitions > 1. Logs progress per stage.
/// Throws curvemesh::Error of the failing stage. A curved mesh that is not certified valid (any
/// invalid or undecided element) throws Error(Stage::quality, ExitCode::curving) — after the
/// result's facts were filled, see run_pipeline_unchecked.
PipelineResult run_pipeline(const PipelineOptions& options, const Log& log);

/// Same as run_pipeline but returns uncertified results instead of throwing on them (for the
/// regression suite and benchmarks, which report them).
PipelineResult run_pipeline_unchecked(const PipelineOptions& options, const Log& log);

/// The error to raise for `result`: Error(quality, 5) when its curved mesh is not certified valid;
/// Error(curving, 5) when it is but the curving held boundary nodes back off the CAD
/// (curving.report.relaxed_edges), unless allow_off_cad (the CLI's --allow-partial); else empty.
std::optional<Error> certification_error(const PipelineResult& result, bool allow_off_cad = false);

/// The mesh the job writes, as the writers take it: the curved mesh (order 2, or 3 and 4) or the linear one,
/// with the output groups (output_tet_group / output_triangle_group and their names, when set)
/// and the partition (when made). The CLI writes it; the Python module returns it.
io::VolumeMeshData output_mesh_data(const PipelineResult& result);

}  // namespace curvemesh
