// The JSON report of a job (`--report FILE.json`): inputs, per-stage facts, quality and timings.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "curvemesh/core/error.h"
#include "curvemesh/pipeline/pipeline.h"

namespace curvemesh {

/// Builds the report. Keys (always present unless marked):
///   input, output, version, units,
///   cad {solids, faces, edges, vertices, bbox_diagonal, volume, sewn, free_edges, min_edge_length},
///   surface {triangles, min_angle_deg, pct_below_20deg, pct_below_10deg},
///   volume_from: "tetgen", or "input mesh" (--mesh), then also
///   input_mesh {path, format, input_tetrahedra, prisms_split, pyramids_split, boundary_triangles,
///               triangles_by_tag, triangles_by_projection, nodes_on_cad_vertices / edges / faces,
///               max_snap_rel (largest move of a boundary node onto the CAD / its local edge length)},
///   mesh {nodes, tetrahedra, boundary_triangles, order, units, scale_from_file, size, linear_volume}:
///        units is the unit of the written coordinates (--units), scale_from_file what the file's
///        coordinates were multiplied by; size and linear_volume are in that unit, every other
///        length of the report in the file's (`units`),
///   curving {iterations, theta[], converged, stop_reason, boundary_gap_max, boundary_gap_rel, criterion,
///            mode, relaxed_edges, relaxed_corners, relaxed_cad_corners [[vertex, face]], ...}           (order 2)
///   quality {certified_valid, certified_invalid, undecided, min_scaled_jacobian,
///            mean_scaled_jacobian, min_det_ratio, straight_nonpositive, histogram{label: count}}                         (order 2)
///   geometry {max_boundary_node_distance_rel, max_curved_face_deviation_rel,
///             max_straight_face_deviation_rel, mean_*}                                               (order 2)
///   timings_s {cad, surface, volume, curving, quality, write, total}: wall seconds; surface, volume
///            and curving add up every attempt (surface.attempts > 1 after retries);
///            quality_certify, quality_fidelity: the final certification and the distances to the
///            CAD, both part of quality (order 2).
nlohmann::json report_json(const PipelineResult& result, const std::string& output);

/// The report of a job that failed with `error` before it had a mesh to report:
///   input, output (""), version, error {stage, exit_code, message}.
/// A report_json(...) of a finished job whose mesh was not certified gets the same "error" key
/// from the CLI.
nlohmann::json error_report_json(const std::string& input, const Error& error);
nlohmann::json error_json(const Error& error);

/// The report's "quality" object (keys above); shared with curvemesh-check.
nlohmann::json quality_json(const QualityReport& quality);
/// The report's "geometry" object (keys above); shared with curvemesh-check.
nlohmann::json geometry_json(const FidelityReport& fidelity);

/// Writes `report` (pretty-printed) atomically to `path`.
void write_report(const std::string& path, const nlohmann::json& report);

}  // namespace curvemesh
