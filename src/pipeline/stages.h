// pipeline, private: the stages that pipeline.cpp chains and input_mesh_run.cpp reuses.
#pragma once

#include <string>
#include <vector>

#include "curvemesh/core/deadline.h"
#include "curvemesh/pipeline/pipeline.h"
#include "curvemesh/pipeline/surface_run.h"

namespace curvemesh::pipeline_detail {

std::string fixed(double value, int digits);

/// Tells options.on_stage that `stage` starts, after checking the deadline.
void enter_stage(const PipelineOptions& options, const Deadline& deadline, Stage stage, const char* where);

/// Runs `stage` and adds its wall time to `seconds`.
template <typename Fn>
auto timed(double& seconds, Fn&& stage) {
  Stopwatch watch;
  auto value = stage();
  seconds += watch.seconds();
  return value;
}

/// The cad stage: loads options.input into result->cad, times and logs it.
void load_cad_stage(const PipelineOptions& options, const Deadline& deadline, PipelineResult* result, const Log& log);

/// options.curving for one attempt (threads, deadline; partial steps left to the repair).
CurvingOptions attempt_curving_options(const PipelineOptions& options, const Deadline& deadline);

/// Curves `volume` onto the CAD: the elastic loop toward the parametric mid-nodes, then the repair
/// of what it left. Boundary-only curving (the naive baseline) is not repaired.
/// `following` (optional): a boundary layer's edges (curving.h's CarriedEdges), each with the wall
/// edge at the base of its two columns ((-1, -1) for an edge along a column, which stays straight)
/// and the share of that wall edge's bulge it takes.
CurvingResult curve_onto_cad(const TetMesh& volume, const CadModel& cad, const CurvingOptions& options, const Log& log,
                             const CarriedEdges* following = nullptr);

/// Orders 3, 4: the boundary nodes on the CAD (order_p_nodes.h), then the order-p loop
/// (curving_order_p.h), then (elastic curving) the optimiser's repair of the nodes it left short.
HighOrderCurvingResult curve_onto_cad_order_p(const TetMesh& volume, const CadModel& cad, int order,
                                              const CurvingOptions& options, const Log& log);

/// The stages after curving (orders 2 to 4): optimize (with options.optimize), then certify and
/// measure result->curving's (or result->high_order's) mesh into result's quality facts.
void optimize_and_certify(const PipelineOptions& options, const Deadline& deadline, PipelineResult* result,
                          const Log& log);

/// The CAD faces `spec` names: "all", "solid:N" (the faces bounding solid N) or ids "3,5,7".
/// Throws Error(cli, usage) naming what is wrong.
std::vector<int> boundary_layer_faces(const std::string& spec, const CadModel& cad);

/// 2D domains: the CAD edges `spec` names, "all" or ids "1,4". Throws Error(cli, usage).
std::vector<int> boundary_layer_edges(const std::string& spec, const CadModel& cad);

/// A mesh with options.boundary_layer on `surface`: the layer (extrude_boundary_layer), TetGen's
/// core against its top, joined; the layer's side nodes put onto their CAD face or edge. Fills
/// result->boundary_layer, tet_layer, output_tet_group and output_region_names.
TetMesh mesh_with_boundary_layer(const SurfaceMesh& surface, const std::vector<std::vector<int>>& face_solids,
                                 const PipelineOptions& options, const VolumeOptions& volume_options,
                                 PipelineResult* result, CarriedEdges* following, const Log& log);

/// The wall's curving carried up a boundary layer: the `following` edges that are boundary edges
/// (on a side face) get their straight midpoint plus weight x their leader's bulge (target minus
/// straight midpoint) as target, back onto their CAD face (`side_edges` of them; without this the
/// thin side triangles fold where the CAD edge bulges into them); the others are returned for
/// curve_mesh to prescribe (curving.h's CarriedEdges).
CarriedEdges carry_layer_curving(const TetMesh& volume, const CadModel& cad, const CarriedEdges& following,
                                 BoundaryTargets* targets, int* side_edges);

/// 2D domains with options.boundary_layer_faces (CAD edge ids): the layer of planar_boundary_layer
/// on `surface`, heights in model units, its new nodes' face parameters from the CAD.
PlanarLayer grow_planar_layer(const PipelineOptions& options, const CadModel& cad, const io::MeshUnit& unit,
                              const SurfaceMesh& surface, const Eigen::Vector3d& normal, const Log& log);

/// How `curved` (the P2 mesh made on layer.mesh, same corner nodes) kept the layer's columns.
PlanarLayerReport measure_planar_layer(const CadModel& cad, const PlanarLayer& layer, const QuadraticTriMesh& curved,
                                       const Eigen::Vector3d& normal);

nlohmann::json planar_layer_json(const PlanarLayerReport& report, double scale_from_file);

}  // namespace curvemesh::pipeline_detail
