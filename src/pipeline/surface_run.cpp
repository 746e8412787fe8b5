// Curved P2 triangle meshes of surfaces and 2D domains, see curvemesh/pipeline/surface_run.h.
#include "curvemesh/pipeline/surface_run.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/curving/control_net.h"
#include "curvemesh/curving/targets.h"
#include "curvemesh/pipeline/version.h"
#include "pipeline/stages.h"

namespace curvemesh {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using pipeline_detail::fixed;

CadModel load_surfaces(const PipelineOptions& options, const Deadline& deadline, const Log& log) {
  CadOptions cad_options = options.cad;
  cad_options.surface_only = true;
  cad_options.deadline = deadline;
  cad_options.threads = options.threads;
  return load_cad(options.input, cad_options, log);
}

// The surface mesh as the linear mesh the curving targets take (triangles only, no tets).
TetMesh as_boundary(const SurfaceMesh& s) {
  TetMesh m;
  m.vertices = s.vertices;
  m.tets = Tets(0, 4);
  m.boundary_triangles = s.triangles;
  m.boundary_face = s.triangle_face;
  m.curve_segments = s.curve_segments;
  m.segment_curve = s.segment_curve;
  m.vertex_on = s.vertex_on;
  return m;
}

// The P2 mesh with every mid-node on its target; `straight` gets the straight midpoints.
QuadraticTriMesh p2_on_targets(const SurfaceMesh& s, const BoundaryTargets& targets, Points* straight) {
  const MeshEdges edges = mesh_edges(Tets(0, 4), s.triangles);
  const Eigen::Index nv = s.vertices.rows(), ne = edges.edges.rows();
  QuadraticTriMesh m;
  m.nodes.resize(nv + ne, 3);
  m.nodes.topRows(nv) = s.vertices;
  m.node_dim.resize(nv + ne);
  m.node_entity.resize(nv + ne);
  m.node_param = Params::Zero(nv + ne, 2);
  m.node_dim.head(nv) = s.vertex_on.dim;
  m.node_entity.head(nv) = s.vertex_on.entity;
  m.node_param.topRows(nv) = s.vertex_on.param;
  *straight = m.nodes;
  for (Eigen::Index e = 0; e < ne; ++e)
    straight->row(nv + e) = 0.5 * (s.vertices.row(edges.edges(e, 0)) + s.vertices.row(edges.edges(e, 1)));
  m.nodes.bottomRows(ne) = straight->bottomRows(ne);
  const bool has_params = targets.params.rows() == targets.edges.rows();
  for (Eigen::Index b = 0; b < targets.edges.rows(); ++b) {
    const int e = find_edge(edges.edges, targets.edges(b, 0), targets.edges(b, 1));
    if (e < 0) continue;
    m.nodes.row(nv + e) = targets.midpoints.row(b);
    m.node_dim(nv + e) = targets.dim(b);
    m.node_entity(nv + e) = targets.entity(b);
    if (has_params) m.node_param.row(nv + e) = targets.params.row(b);
  }
  m.triangles.resize(s.triangles.rows(), 6);
  for (Eigen::Index f = 0; f < s.triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      m.triangles(f, k) = s.triangles(f, k);
      m.triangles(f, 3 + k) = static_cast<int>(nv + edges.tri_edges(f, k));
    }
  m.triangle_face = s.triangle_face;
  m.lines.resize(s.curve_segments.rows(), 3);
  m.line_curve = s.segment_curve;
  for (Eigen::Index i = 0; i < s.curve_segments.rows(); ++i)
    m.lines.row(i) << s.curve_segments(i, 0), s.curve_segments(i, 1),
        static_cast<int>(nv + find_edge(edges.edges, s.curve_segments(i, 0), s.curve_segments(i, 1)));
  return m;
}

// The normal each triangle's Jacobian is measured against: the plane's, else the straight triangle's.
std::vector<Vector3d> triangle_normals(const Points& nodes, const Tris6& tris, const Vector3d* plane_normal) {
  std::vector<Vector3d> n(tris.rows());
  for (Eigen::Index f = 0; f < tris.rows(); ++f) {
    if (plane_normal) {
      n[f] = *plane_normal;
      continue;
    }
    const Vector3d a = nodes.row(tris(f, 0)), b = nodes.row(tris(f, 1)), c = nodes.row(tris(f, 2));
    n[f] = (b - a).cross(c - a).normalized();
  }
  return n;
}

TriangleCertification certify_triangles(const QuadraticTriMesh& m, const Vector3d* plane_normal) {
  const std::vector<double> ratio = triangle_jacobian_ratios(m.nodes, m.triangles, triangle_normals(m.nodes, m.triangles, plane_normal));
  TriangleCertification c;
  c.min_ratio = ratio.empty() ? 0 : ratio[0];
  for (size_t f = 0; f < ratio.size(); ++f) {
    (ratio[f] > 0 ? c.valid : c.invalid)++;
    if (ratio[f] <= c.min_ratio) c.min_ratio = ratio[f], c.worst = static_cast<int>(f);
  }
  return c;
}

// A mid-node's way back from its target toward the straight midpoint, on its CAD entity.
struct WayBack {
  int node = -1;
  Vector2d param_target = Vector2d::Zero(), param_straight = Vector2d::Zero();
  bool on_cad = false;  // the straight midpoint's projection is a usable end
};

Vector3d point_at(const CadModel& cad, const QuadraticTriMesh& m, const WayBack& w, double s, Vector2d* param) {
  *param = w.param_straight + s * (w.param_target - w.param_straight);
  const int dim = m.node_dim(w.node), entity = m.node_entity(w.node);
  return dim == 1 ? edge_point(cad, entity, (*param)(0)) : face_point(cad, entity, *param);
}

WayBack way_back(const CadModel& cad, const QuadraticTriMesh& m, const Points& straight, int node) {
  WayBack w;
  w.node = node;
  w.param_target = m.node_param.row(node).transpose();
  const Vector3d mid = straight.row(node).transpose();
  const double reach = (m.nodes.row(node) - straight.row(node)).norm();
  try {
    if (m.node_dim(node) == 1) {
      double t = w.param_target(0);
      const EdgePoint q = project_to_edge(cad, m.node_entity(node), mid, &t);
      w.param_straight = Vector2d(q.t, 0);
    } else {
      const FacePoint q = project_to_face(cad, m.node_entity(node), mid, &w.param_target);
      w.param_straight = q.uv;
    }
    Vector2d p;
    w.on_cad = (point_at(cad, m, w, 0, &p) - mid).norm() <= 2 * reach + 1e-12;
  } catch (const Error&) {
    w.on_cad = false;
  }
  return w;
}

double worst_ratio(const QuadraticTriMesh& m, const std::vector<int>& tris) {
  double worst = std::numeric_limits<double>::infinity();
  Tris6 sub(static_cast<Eigen::Index>(tris.size()), 6);
  for (size_t i = 0; i < tris.size(); ++i) sub.row(static_cast<Eigen::Index>(i)) = m.triangles.row(tris[i]);
  for (double r : triangle_jacobian_ratios(m.nodes, sub, triangle_normals(m.nodes, sub, nullptr)))
    worst = std::min(worst, r);
  return worst;
}

// Where the normal Jacobian is not certified, the triangles' mid-nodes go back toward the straight
// midpoint along the CAD (s = 1 the target, 0 the straight midpoint's projection), each to the
// largest s that certifies its triangles, else the best; triangles still invalid after that get
// straight mid-nodes (off the CAD).
void fix_surface(const CadModel& cad, const Points& straight, QuadraticTriMesh* m, SurfaceRunResult* r) {
  const Eigen::Index nv = m->triangles.size() ? m->triangles.leftCols(3).maxCoeff() + 1 : 0;
  std::vector<std::vector<int>> node_tris(m->nodes.rows());
  for (Eigen::Index f = 0; f < m->triangles.rows(); ++f)
    for (int k = 3; k < 6; ++k) node_tris[m->triangles(f, k)].push_back(static_cast<int>(f));
  auto invalid_mid_nodes = [&] {
    const std::vector<double> ratio = triangle_jacobian_ratios(m->nodes, m->triangles, triangle_normals(m->nodes, m->triangles, nullptr));
    std::vector<int> nodes;
    for (size_t f = 0; f < ratio.size(); ++f)
      if (!(ratio[f] > 0))
        for (int k = 3; k < 6; ++k)
          if ((m->nodes.row(m->triangles(f, k)) - straight.row(m->triangles(f, k))).norm() > 0)
            nodes.push_back(m->triangles(f, k));
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    return nodes;
  };
  std::vector<char> moved(m->nodes.rows(), 0);
  for (int pass = 0; pass < 4; ++pass) {
    const std::vector<int> nodes = invalid_mid_nodes();
    if (nodes.empty()) break;
    for (int node : nodes) {
      if (node < nv || m->node_dim(node) < 1 || m->node_dim(node) > 2) continue;
      const WayBack w = way_back(cad, *m, straight, node);
      if (!w.on_cad) continue;
      double best_s = 1, best = worst_ratio(*m, node_tris[node]);
      const Vector3d start = m->nodes.row(node).transpose();
      const Vector2d start_param = m->node_param.row(node).transpose();
      for (double s : {0.75, 0.5, 0.25, 0.0}) {
        if (best > 0) break;
        Vector2d p;
        m->nodes.row(node) = point_at(cad, *m, w, s, &p).transpose();
        const double q = worst_ratio(*m, node_tris[node]);
        if (q > best) best = q, best_s = s;
      }
      Vector2d p = start_param;
      const Vector3d chosen = best_s == 1 ? start : point_at(cad, *m, w, best_s, &p);
      m->nodes.row(node) = chosen.transpose();
      m->node_param.row(node) = p.transpose();
      if (best_s < 1) moved[node] = 1;
    }
  }
  for (int node : invalid_mid_nodes()) {  // off the CAD: max_node_distance shows it
    m->nodes.row(node) = straight.row(node);
    ++r->straight_nodes;
  }
  for (Eigen::Index n = 0; n < m->nodes.rows(); ++n) r->moved_back_nodes += moved[n];
}

// Distance of each node to its CAD entity (vertex, edge, face), seeded by its parameters.
double max_node_distance(const CadModel& cad, const QuadraticTriMesh& m) {
  double worst = 0;
  for (Eigen::Index n = 0; n < m.nodes.rows(); ++n) {
    const Vector3d x = m.nodes.row(n).transpose();
    const int entity = m.node_entity(n);
    double d = 0;
    if (m.node_dim(n) == 0) {
      d = (vertex_point(cad, entity) - x).norm();
    } else if (m.node_dim(n) == 1) {
      double t = m.node_param(n, 0);
      d = project_to_edge(cad, entity, x, &t).distance;
    } else {
      const Vector2d uv = m.node_param.row(n).transpose();
      d = project_to_face(cad, entity, x, &uv).distance;
    }
    worst = std::max(worst, d);
  }
  return worst;
}

// 2D: every triangle oriented along `normal`.
void orient_along(const Vector3d& normal, QuadraticTriMesh* m) {
  for (Eigen::Index f = 0; f < m->triangles.rows(); ++f) {
    const Vector3d a = m->nodes.row(m->triangles(f, 0)), b = m->nodes.row(m->triangles(f, 1)),
                   c = m->nodes.row(m->triangles(f, 2));
    if ((b - a).cross(c - a).dot(normal) >= 0) continue;
    std::swap(m->triangles(f, 1), m->triangles(f, 2));
    std::swap(m->triangles(f, 3), m->triangles(f, 5));
  }
}

void curve_in_plane(const PipelineOptions& options, const Deadline& deadline, const Vector3d& normal,
                    const Points& straight, QuadraticTriMesh* m, SurfaceRunResult* r, const Log& log) {
  if (options.curving.mode == CurveMode::boundary_only) return;
  std::vector<char> fixed_nodes(m->nodes.rows());
  for (Eigen::Index n = 0; n < m->nodes.rows(); ++n) fixed_nodes[n] = m->node_dim(n) <= 1;
  const Points targets = m->nodes;
  m->nodes = straight;
  CurvingOptions curving = options.curving;
  curving.deadline = deadline;
  r->planar = curve_planar(m->triangles, fixed_nodes, targets, normal, curving, &m->nodes);
  const PlanarCurvingReport& p = *r->planar;
  int off = 0;
  for (Eigen::Index n = 0; n < m->nodes.rows(); ++n) {
    if (fixed_nodes[n] && (m->nodes.row(n) - targets.row(n)).norm() > 0) ++off;
    if (m->node_dim(n) == 2) {  // interior nodes moved in the plane: their face parameters again
      const Vector2d uv = m->node_param.row(n).transpose();
      m->node_param.row(n) = project_to_face(r->cad, m->node_entity(n), m->nodes.row(n).transpose(), &uv).uv.transpose();
    }
  }
  r->straight_nodes = off;
  log.info("curving: 2D elasticity, " + std::to_string(p.iterations) + " iteration(s), " +
           stop_reason_name(p.stop_reason) + "; " + std::to_string(off) + " boundary node(s) off the CAD");
}

}  // namespace

bool coplanar_faces(const CadModel& cad, Vector3d* normal) {
  const double tol = 1e-9 * cad.info.bbox_diagonal;
  Eigen::Vector4d first = Eigen::Vector4d::Zero();
  for (int f = 1; f <= cad.info.faces; ++f) {
    Eigen::Vector4d plane;
    if (!face_plane(cad, f, &plane)) return false;
    if (f == 1) {
      first = plane;
      continue;
    }
    const double sign = plane.head<3>().dot(first.head<3>()) < 0 ? -1 : 1;
    if ((sign * plane.head<3>() - first.head<3>()).norm() > 1e-9 || std::abs(sign * plane(3) - first(3)) > tol) return false;
  }
  if (normal && cad.info.faces > 0) *normal = first.head<3>();
  return cad.info.faces > 0;
}

SurfaceRunResult run_triangle_pipeline(const PipelineOptions& options, TriangleMode mode, const Log& log) {
  Stopwatch total;
  const Deadline deadline = deadline_in(options.time_limit_seconds);
  SurfaceRunResult r;
  r.mode = mode;
  r.allow_partial = options.curving.allow_partial;
  if (options.on_stage) options.on_stage(Stage::cad);
  r.cad = pipeline_detail::timed(r.seconds_cad, [&] { return load_surfaces(options, deadline, log); });
  const CadInfo& info = r.cad.info;
  r.mesh_unit = io::mesh_unit(options.units, info.units, info.unit_in_meters);
  Vector3d normal = Vector3d::UnitZ();
  if (mode == TriangleMode::planar)
    CURVEMESH_VERIFY(coplanar_faces(r.cad, &normal), Stage::cad, ExitCode::input,
                     "cad: " << options.input << ": --dim 2 needs a planar domain, and the " << info.faces
                             << " faces are not all in one plane");
  log.info(std::string("cad: ") + std::to_string(info.faces) + " faces, " + std::to_string(info.edges) + " edges, " +
           (mode == TriangleMode::planar ? "one plane (2D domain)" : "meshed as surfaces") + ", diagonal " +
           fixed(info.bbox_diagonal, 4) + " [" + fixed(r.seconds_cad, 2) + " s]");
  r.size = resolve_size(options, info);
  SurfaceOptions surface_options = options.surface;
  if (surface_options.size <= 0) surface_options.size = r.size;
  surface_options.min_size /= r.mesh_unit.scale_from_file;
  surface_options.deadline = deadline;
  surface_options.threads = options.threads;
  if (options.on_stage) options.on_stage(Stage::surface);
  r.surface = pipeline_detail::timed(r.seconds_surface, [&] { return mesh_surface(r.cad, surface_options, log); });
  log.info("surface: " + std::to_string(r.surface.triangles.rows()) + " triangles [" + fixed(r.seconds_surface, 2) + " s]");
  if (!options.boundary_layer_faces.empty()) {
    CURVEMESH_VERIFY(mode == TriangleMode::planar, Stage::cli, ExitCode::usage,
                     "--bl-faces with triangles: boundary layers grow in 2D domains only, not with --surface-only");
    r.layer = pipeline_detail::timed(r.seconds_surface, [&] {
      return pipeline_detail::grow_planar_layer(options, r.cad, r.mesh_unit, r.surface, normal, log);
    });
    r.surface = r.layer->mesh;
  }

  check_deadline(deadline, Stage::curving, "start");
  if (options.on_stage) options.on_stage(Stage::curving);
  Points straight;
  pipeline_detail::timed(r.seconds_curving, [&] {
    const BoundaryTargets targets = compute_boundary_targets(as_boundary(r.surface), r.cad, log);
    r.mesh = p2_on_targets(r.surface, targets, &straight);
    r.mesh.planar = mode == TriangleMode::planar;
    if (r.layer) r.mesh.triangle_layer = r.layer->triangle_layer, r.mesh.layer_group = info.faces + 1;
    if (r.mesh.planar) orient_along(normal, &r.mesh);
    r.boundary_only = certify_triangles(r.mesh, r.mesh.planar ? &normal : nullptr);
    log.info("curving: mid-nodes on the CAD (boundary-only): " + std::to_string(r.boundary_only.invalid) + " of " +
             std::to_string(r.mesh.triangles.rows()) + " triangles not certified");
    if (r.mesh.planar) {
      curve_in_plane(options, deadline, normal, straight, &r.mesh, &r, log);
    } else if (r.boundary_only.invalid > 0 && options.curving.mode != CurveMode::boundary_only) {
      fix_surface(r.cad, straight, &r.mesh, &r);
      log.info("curving: " + std::to_string(r.moved_back_nodes) + " mid-node(s) moved back along the CAD, " +
               std::to_string(r.straight_nodes) + " left straight (off the CAD)");
    }
    return 0;
  });
  if (options.on_stage) options.on_stage(Stage::quality);
  check_deadline(deadline, Stage::quality, "certification");
  pipeline_detail::timed(r.seconds_quality, [&] {
    r.certification = certify_triangles(r.mesh, r.mesh.planar ? &normal : nullptr);
    r.max_node_distance = max_node_distance(r.cad, r.mesh);
    return 0;
  });
  r.max_node_distance_rel = info.bbox_diagonal > 0 ? r.max_node_distance / info.bbox_diagonal : 0;
  if (r.layer) {
    r.layer_report = pipeline_detail::measure_planar_layer(r.cad, *r.layer, r.mesh, normal);
    r.layer_report->growth = options.boundary_layer.growth;
    r.layer_report->group = r.mesh.layer_group;
    const PlanarLayerReport& l = *r.layer_report;
    log.info("2d layer: column angle to the wall normal median " + fixed(l.angle_median_deg, 2) + ", max " +
             fixed(l.angle_max_deg, 2) + " deg (straight: max " + fixed(l.straight_angle_max_deg, 2) +
             "); layer 1 thickness change median " + fixed(100 * l.thickness_change_median.front(), 3) + "%, max " +
             fixed(100 * l.thickness_change_max.front(), 3) + "%");
  }
  log.info("quality: " + std::to_string(r.certification.valid) + " of " + std::to_string(r.mesh.triangles.rows()) +
           " triangles certified valid, min Jacobian ratio " + fixed(r.certification.min_ratio, 4) +
           "; nodes within " + fixed(r.max_node_distance_rel * 1e9, 3) + "e-9 x diagonal of the CAD");
  r.seconds_total = total.seconds();
  return r;
}

std::optional<Error> triangle_certification_error(const SurfaceRunResult& r) {
  std::ostringstream os;
  if (r.certification.invalid > 0) {
    os << "the curved triangle mesh is not certified valid: " << r.certification.invalid << " of "
       << r.mesh.triangles.rows() << " triangles";
    return Error(Stage::quality, ExitCode::curving, os.str());
  }
  if (r.straight_nodes > 0 && !r.allow_partial) {
    os << r.straight_nodes << " boundary node(s) could not be put on the CAD with the triangles certified "
       << "(--allow-partial keeps such a mesh)";
    return Error(Stage::curving, ExitCode::curving, os.str());
  }
  return std::nullopt;
}

nlohmann::json triangle_report_json(const SurfaceRunResult& r, const std::string& output) {
  using nlohmann::json;
  const CadInfo& info = r.cad.info;
  json report = {{"input", info.path}, {"output", output}, {"version", kVersion}, {"units", info.units},
                 {"mode", r.mode == TriangleMode::planar ? "2d" : "surface"}};
  report["cad"] = {{"format", info.format}, {"solids", info.solids}, {"faces", info.faces}, {"edges", info.edges},
                   {"free_edges", info.free_edges}, {"bbox_diagonal", info.bbox_diagonal},
                   {"sew_tolerance", info.sew_tolerance}};
  report["mesh"] = {{"units", r.mesh_unit.name}, {"scale_from_file", r.mesh_unit.scale_from_file},
                    {"size", r.size * r.mesh_unit.scale_from_file}, {"nodes", r.mesh.nodes.rows()},
                    {"triangles", r.mesh.triangles.rows()}, {"lines", r.mesh.lines.rows()}, {"order", 2}};
  json curving = {{"boundary_only_invalid", r.boundary_only.invalid},
                  {"boundary_only_min_ratio", r.boundary_only.min_ratio},
                  {"moved_back_nodes", r.moved_back_nodes},
                  {"nodes_off_cad", r.straight_nodes}};
  if (r.planar)
    curving.update({{"iterations", r.planar->iterations}, {"theta", r.planar->theta}, {"converged", r.planar->converged},
                    {"stop_reason", stop_reason_name(r.planar->stop_reason)}, {"boundary_gap_max", r.planar->gap_max}});
  report["curving"] = curving;
  if (r.layer_report) report["boundary_layer"] = pipeline_detail::planar_layer_json(*r.layer_report, r.mesh_unit.scale_from_file);
  report["quality"] = {{"certified_valid", r.certification.valid},
                       {"certified_invalid", r.certification.invalid},
                       {"min_jacobian_ratio", r.certification.min_ratio},
                       {"worst_triangle", r.certification.worst},
                       {"jacobian", r.mode == TriangleMode::planar ? "det J (plane normal)"
                                                                   : "normal Jacobian against the straight triangle's normal"}};
  report["geometry"] = {{"max_node_distance", r.max_node_distance}, {"max_node_distance_rel", r.max_node_distance_rel}};
  report["timings_s"] = {{"cad", r.seconds_cad}, {"surface", r.seconds_surface}, {"curving", r.seconds_curving},
                         {"quality", r.seconds_quality}, {"total", r.seconds_total}};
  return report;
}

}  // namespace curvemesh
