#include "curvemesh/pipeline/report.h"

#include "curvemesh/io/atomic_file.h"
#include "curvemesh/pipeline/version.h"
#include "curvemesh/volume/volume.h"

namespace curvemesh {
namespace {

// Lengths in the mesh's unit (scale from the file's).
nlohmann::json boundary_layer_json(const BoundaryLayerReport& b, double scale) {
  nlohmann::json shrunk = nlohmann::json::array();
  for (const LayerShrink& s : b.shrunk)
    shrunk.push_back({{"face", s.face}, {"gap", s.gap}, {"angle", s.angle}, {"side", s.side}, {"flat", s.flat}});
  return {{"faces", b.faces},
          {"layers", b.layers},
          {"growth", b.growth},
          {"first_height", b.first_height * scale},
          {"thickness", b.thickness * scale},
          {"columns", b.columns},
          {"side_columns", b.side_columns},
          {"prisms", b.prisms},
          {"layer_tetrahedra", b.layer_tets},
          {"core_tetrahedra", b.core_tets},
          {"lowered_columns", b.lowered_columns},
          {"min_thickness", b.min_thickness * scale},
          {"median_thickness", b.median_thickness * scale},
          {"max_thickness", b.max_thickness * scale},
          {"min_first_aspect_ratio", b.min_first_aspect},
          {"median_first_aspect_ratio", b.median_first_aspect},
          {"lowered_by_face", shrunk},
          {"volume_group", b.region}};
}

}  // namespace

nlohmann::json report_json(const PipelineResult& result, const std::string& output) {
  using nlohmann::json;
  const CadInfo& info = result.cad.info;
  json report;
  report["input"] = result.input;
  report["output"] = output;
  report["version"] = kVersion;
  report["units"] = info.units;
  report["cad"] = {{"format", info.format},
                   {"solids", info.solids},
                   {"faces", info.faces},
                   {"edges", info.edges},
                   {"vertices", info.vertices},
                   {"bbox_diagonal", info.bbox_diagonal},
                   {"volume", info.volume},
                   {"sewn", info.sewn},
                   {"free_edges", info.free_edges},
                   {"sew_tolerance", info.sew_tolerance},
                   {"sew_tolerance_rel", info.bbox_diagonal > 0 ? info.sew_tolerance / info.bbox_diagonal : 0.0},
                   {"sew_attempts", info.sew_attempts},
                   {"min_edge_length", info.min_edge_length},
                   {"fuse_seconds", info.fuse_seconds}};
  const SurfaceQuality& sq = result.surface_quality;
  report["surface"] = {{"triangles", result.surface.triangles.rows()},
                       {"vertices", result.surface.vertices.rows()},
                       {"min_angle_deg", sq.min_angle_deg},
                       {"pct_below_20deg", sq.pct_below_20deg},
                       {"pct_below_10deg", sq.pct_below_10deg},
                       {"attempts", result.attempts},
                       {"kept_attempt", result.kept_attempt}};
  report["volume_from"] = result.input_mesh ? "input mesh" : "tetgen";
  if (result.input_mesh) {
    const InputMeshReport& m = *result.input_mesh;
    report["input_mesh"] = {{"path", m.path},
                            {"format", m.format},
                            {"input_tetrahedra", m.input_tets},
                            {"prisms_split", m.prisms},
                            {"pyramids_split", m.pyramids},
                            {"boundary_triangles", m.boundary_triangles},
                            {"triangles_by_tag", m.triangles_by_tag},
                            {"triangles_by_projection", m.triangles_by_projection},
                            {"nodes_on_cad_vertices", m.nodes_on_vertices},
                            {"nodes_on_cad_edges", m.nodes_on_edges},
                            {"nodes_on_cad_faces", m.nodes_on_faces},
                            {"max_snap_rel", m.max_snap_rel}};
  }
  if (result.boundary_layer) report["boundary_layer"] = boundary_layer_json(*result.boundary_layer, result.mesh_unit.scale_from_file);
  const bool curved = result.curving.has_value();
  const bool high_order = result.high_order.has_value();
  const double scale = result.mesh_unit.scale_from_file;  // the "mesh" lengths are in the mesh's unit
  report["mesh"] = {{"nodes", high_order ? result.high_order->mesh.nodes.rows()
                                         : curved ? result.curving->mesh.nodes.rows() : result.volume.vertices.rows()},
                    {"tetrahedra", result.volume.tets.rows()},
                    {"boundary_triangles", result.volume.boundary_triangles.rows()},
                    {"order", high_order ? result.high_order->mesh.order : curved ? 2 : 1},
                    {"units", result.mesh_unit.name},
                    {"scale_from_file", scale},
                    {"size", result.size * scale},
                    {"linear_volume", mesh_volume_sum(result.volume.vertices, result.volume.tets) * scale * scale * scale}};
  if (curved || high_order) {
    const CurvingReport& c = curved ? result.curving->report : result.high_order->report;
    report["curving"] = {{"iterations", c.iterations},
                         {"theta", c.theta},
                         {"converged", c.converged},
                         {"stop_reason", stop_reason_name(c.stop_reason)},
                         {"boundary_gap_max", c.boundary_gap_max},
                         {"boundary_gap_rel", c.boundary_gap_rel},
                         {"criterion", theta_criterion_name(c.criterion)},
                         {"mode", curve_mode_name(c.mode)},
                         {"fully_prescribed_elements", c.fully_prescribed_elements},
                         {"relaxed_edges", c.relaxed_edges},
                         {"slid_targets", c.slid_targets},
                         {"repair_targets", c.repair_targets},
                         {"repaired_nodes", c.repaired_nodes},
                         {"repair_seconds", c.repair_seconds},
                         {"stiffened_elements", c.stiffened_elements},
                         {"locally_improved_nodes", c.locally_improved_nodes},
                         {"relaxed_corners", c.relaxed_corner_vertices.size()},
                         {"relaxed_cad_corners", c.relaxed_cad_corners},
                         {"band_elements", c.band_elements},
                         {"solve_seconds", c.solve_seconds},
                         {"theta_seconds", c.theta_seconds}};
  }
  if (result.optimization) {
    const OptimizeReport& o = *result.optimization;
    // The scaled Jacobians here are the coefficient bounds the optimiser works on (min / max of the
    // det J Bézier coefficients); quality.min_scaled_jacobian is the tighter certified value.
    report["optimize"] = {{"threshold", o.threshold},
                          {"patches", o.patches},
                          {"bad_elements_before", o.bad_elements},
                          {"bad_elements_after", o.bad_after},
                          {"moved_nodes", o.moved_nodes},
                          {"passes", o.passes},
                          {"iterations", o.iterations},
                          {"min_scaled_jacobian_before", o.min_quality_before},
                          {"min_scaled_jacobian_after", o.min_quality_after},
                          {"seconds", o.seconds}};
  }
  if (result.quality) report["quality"] = quality_json(*result.quality);
  if (result.quality && result.worst_element) {
    const WorstElement& w = *result.worst_element;
    nlohmann::json edges = nlohmann::json::array(), vertices = nlohmann::json::array();
    for (const auto& [edge, angle] : w.cad_edges) edges.push_back({{"edge", edge}, {"face_normal_angle_deg", angle}});
    for (const auto& [vertex, angle] : w.cad_vertices) vertices.push_back({{"vertex", vertex}, {"corner_angle_deg", angle}});
    const Eigen::Vector3d c = w.centroid * result.mesh_unit.scale_from_file;
    report["quality"]["worst_element"] = {{"tet", w.tet},           {"scaled_jacobian", w.scaled_jacobian},
                                          {"centroid", {c(0), c(1), c(2)}}, {"cad_faces", w.cad_faces},
                                          {"cad_edges", edges},     {"cad_vertices", vertices}};
  }
  if (result.fidelity) report["geometry"] = geometry_json(*result.fidelity);
  if (result.partition) {
    const io::TetPartition& p = *result.partition;
    report["partitions"] = {{"count", p.count},
                            {"method", "metis_kway"},
                            {"contiguous", p.contiguous},
                            {"elements", p.elements},
                            {"interface_faces", p.interface_faces},
                            {"seconds", result.partition_seconds}};
  }
  const StageTimings& t = result.timings;
  report["timings_s"] = {{"cad", t.cad},         {"surface", t.surface}, {"volume", t.volume},
                         {"curving", t.curving}, {"optimize", t.optimize}, {"quality", t.quality}, {"write", t.write},
                         {"total", t.total},     {"quality_certify", t.quality_certify},
                         {"quality_fidelity", t.quality_fidelity}};
  return report;
}

nlohmann::json error_json(const Error& error) {
  return {{"stage", stage_name(error.stage())}, {"exit_code", static_cast<int>(error.code())}, {"message", error.what()}};
}

nlohmann::json error_report_json(const std::string& input, const Error& error) {
  return {{"input", input}, {"output", ""}, {"version", kVersion}, {"error", error_json(error)}};
}

nlohmann::json quality_json(const QualityReport& q) {
  nlohmann::json histogram = nlohmann::json::object();
  for (const auto& [label, count] : q.histogram) histogram[label] = count;
  return {{"certified_valid", q.certified_valid},
          {"certified_invalid", q.certified_invalid},
          {"undecided", q.undecided},
          {"min_scaled_jacobian", q.min_scaled_jacobian},
          {"mean_scaled_jacobian", q.mean_scaled_jacobian},
          {"min_det_ratio", q.min_det_ratio},
          {"straight_nonpositive", q.straight_nonpositive},
          {"histogram", histogram}};
}

nlohmann::json geometry_json(const FidelityReport& g) {
  return {{"max_boundary_node_distance_rel", g.max_node_distance_rel},
          {"max_curved_face_deviation_rel", g.max_curved_deviation_rel},
          {"max_straight_face_deviation_rel", g.max_straight_deviation_rel},
          {"mean_curved_face_deviation_rel", g.mean_curved_deviation_rel},
          {"mean_straight_face_deviation_rel", g.mean_straight_deviation_rel},
          {"max_triangle_deviation_ratio", g.max_triangle_deviation_ratio}};
}

void write_report(const std::string& path, const nlohmann::json& report) {
  io::AtomicFile file(path);
  file.write(report.dump(2));
  file.write("\n");
  file.commit();
}

}  // namespace curvemesh
