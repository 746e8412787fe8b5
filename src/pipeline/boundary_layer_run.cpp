// The volume stage with a boundary layer (stages.h): the layer, TetGen's core, one mesh on the CAD.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/core/geometry.h"
#include "pipeline/stages.h"

namespace curvemesh::pipeline_detail {
namespace {

[[noreturn]] void bad_faces(const std::string& spec, const std::string& why) {
  throw Error(Stage::cli, ExitCode::usage, "--bl-faces " + spec + ": " + why);
}

int parse_id(const std::string& spec, const std::string& text) {
  size_t used = 0;
  int id = 0;
  try {
    id = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) bad_faces(spec, "'" + text + "' is not an id (use all, solid:N or ids 3,5)");
  return id;
}

// Puts the layer's nodes on side faces and CAD edges, and the side faces' moved vertices, onto the
// CAD with their parameters.
void project_side_nodes(const CadModel& cad, const BoundaryLayer& layer, int first_layer_node, TetMesh* m) {
  std::vector<int> nodes = layer.moved_vertices;
  for (int v = first_layer_node; v < layer.nodes.rows(); ++v) nodes.push_back(v);
  for (int v : nodes) {
    const int dim = m->vertex_on.dim(v), entity = m->vertex_on.entity(v);
    const Eigen::Vector3d p = m->vertices.row(v).transpose();
    if (dim == 2) {
      const FacePoint f = project_to_face(cad, entity, p);
      m->vertices.row(v) = f.point.transpose();
      m->vertex_on.param.row(v) = f.uv.transpose();
    } else if (dim == 1) {
      const EdgePoint e = project_to_edge(cad, entity, p);
      m->vertices.row(v) = e.point.transpose();
      m->vertex_on.param(v, 0) = e.t;
    }
  }
}

double median(std::vector<double> x) {
  if (x.empty()) return 0;
  std::nth_element(x.begin(), x.begin() + static_cast<long>(x.size() / 2), x.end());
  return x[x.size() / 2];
}

// Measured thickness and first-layer aspect ratio per column.
void measure_columns(const SurfaceMesh& s, const BoundaryLayer& l, const TetMesh& m, BoundaryLayerReport* r) {
  const int columns = static_cast<int>(l.column_base.size()), vs = static_cast<int>(s.vertices.rows());
  std::vector<double> edge_sum(columns, 0), edge_count(columns, 0);
  for (Eigen::Index f = 0; f < s.triangles.rows(); ++f) {
    if (!std::binary_search(l.tet_base_triangle.data(), l.tet_base_triangle.data() + l.tet_base_triangle.size(), f)) continue;
    for (int k = 0; k < 3; ++k) {
      const int a = s.triangles(f, k), b = s.triangles(f, (k + 1) % 3);
      const double length = (s.vertices.row(a) - s.vertices.row(b)).norm();
      for (int v : {a, b}) edge_sum[l.column_of_vertex[v]] += length, edge_count[l.column_of_vertex[v]] += 1;
    }
  }
  std::vector<double> thickness(columns), aspect(columns);
  for (int c = 0; c < columns; ++c) {
    const auto base = m.vertices.row(l.column_base[c]);
    thickness[c] = (m.vertices.row(vs + c * l.layers + l.layers - 1) - base).norm();
    const double first = (m.vertices.row(vs + c * l.layers) - base).norm();
    aspect[c] = edge_sum[c] / std::max(1.0, edge_count[c]) / first;
    r->lowered_columns += l.scale(c) < 1;
  }
  if (columns == 0) return;
  r->min_thickness = *std::min_element(thickness.begin(), thickness.end());
  r->max_thickness = *std::max_element(thickness.begin(), thickness.end());
  r->median_thickness = median(thickness);
  r->min_first_aspect = *std::min_element(aspect.begin(), aspect.end());
  r->median_first_aspect = median(aspect);
}

std::string shrink_line(const std::vector<LayerShrink>& shrunk) {
  std::ostringstream os;
  for (const LayerShrink& s : shrunk)
    os << " face " << s.face << ": " << s.gap << " gap, " << s.angle << " angle, " << s.side << " side, " << s.flat << " flat;";
  return os.str();
}

// Every edge of the layer's tets, as an offset of the wall's curving (the way NekMesh's bl module
// builds curved layers on the curved surface): an edge joining two columns follows the base edge
// of those columns, weighted by the mean of its two ends' chord ratios (the straight edge between
// the two columns at that level over the base edge: an offset's bulge grows and shrinks with its
// chord); an edge along a column stays straight (leader -1).
CarriedEdges layer_edges_following_their_base(const SurfaceMesh& s, const BoundaryLayer& l, const TetMesh& m) {
  const int vs = static_cast<int>(s.vertices.rows());
  auto column = [&](int v) { return v < vs ? l.column_of_vertex[v] : (v - vs) / l.layers; };
  auto level = [&](int v) { return v < vs ? 0 : (v - vs) % l.layers + 1; };
  auto node = [&](int c, int k) { return k == 0 ? l.column_base[c] : vs + c * l.layers + k - 1; };
  auto chord = [&](int ca, int cb, int k) { return (m.vertices.row(node(ca, k)) - m.vertices.row(node(cb, k))).norm(); };
  std::map<std::pair<int, int>, std::pair<std::pair<int, int>, double>> edges;  // edge -> (leader, weight)
  for (Eigen::Index t = 0; t < l.tets.rows(); ++t)
    for (const auto& e : kTetEdge) {
      const int a = std::min(l.tets(t, e[0]), l.tets(t, e[1])), b = std::max(l.tets(t, e[0]), l.tets(t, e[1]));
      const int ca = column(a), cb = column(b);
      if (level(a) == 0 && level(b) == 0) continue;  // a wall edge: the leader itself
      if (ca == cb) {
        edges[{a, b}] = {{-1, -1}, 0.0};
        continue;
      }
      const double base = chord(ca, cb, 0);
      const double weight = base > 0 ? 0.5 * (chord(ca, cb, level(a)) + chord(ca, cb, level(b))) / base : 1.0;
      edges[{a, b}] = {{l.column_base[ca], l.column_base[cb]}, weight};
    }
  CarriedEdges out;
  out.edges.resize(static_cast<Eigen::Index>(edges.size()), 2);
  out.leaders.resize(out.edges.rows(), 2);
  out.weights.resize(out.edges.rows());
  Eigen::Index row = 0;
  for (const auto& [edge, follow] : edges) {
    out.edges.row(row) << edge.first, edge.second;
    out.leaders.row(row) << follow.first.first, follow.first.second;
    out.weights(row++) = follow.second;
  }
  return out;
}

}  // namespace

CarriedEdges carry_layer_curving(const TetMesh& volume, const CadModel& cad, const CarriedEdges& following,
                                 BoundaryTargets* targets, int* side_edges) {
  std::map<std::pair<int, int>, int> row_of;
  for (Eigen::Index b = 0; b < targets->edges.rows(); ++b)
    row_of[{std::min(targets->edges(b, 0), targets->edges(b, 1)), std::max(targets->edges(b, 0), targets->edges(b, 1))}] =
        static_cast<int>(b);
  auto row = [&](int a, int b) {
    const auto it = row_of.find({std::min(a, b), std::max(a, b)});
    return it == row_of.end() ? -1 : it->second;
  };
  auto mid = [&](int a, int b) -> Eigen::Vector3d { return 0.5 * (volume.vertices.row(a) + volume.vertices.row(b)).transpose(); };
  const bool has_params = targets->params.rows() == targets->midpoints.rows();
  *side_edges = 0;
  std::vector<Eigen::Index> interior;
  for (Eigen::Index e = 0; e < following.edges.rows(); ++e) {
    const int a = following.edges(e, 0), b = following.edges(e, 1), la = following.leaders(e, 0), lb = following.leaders(e, 1);
    const int r = row(a, b);
    if (r < 0) {
      interior.push_back(e);
      continue;
    }
    const int leader = la < 0 ? -1 : row(la, lb);
    if (leader < 0 || targets->dim(r) != 2) continue;  // along a column, or on a CAD edge: the CAD's target
    const Eigen::Vector3d bulge = targets->midpoints.row(leader).transpose() - mid(la, lb);
    const FacePoint p = project_to_face(cad, targets->entity(r), mid(a, b) + following.weights(e) * bulge);
    targets->midpoints.row(r) = p.point.transpose();
    if (has_params) targets->params.row(r) = p.uv.transpose();
    ++*side_edges;
  }
  CarriedEdges carried;
  const Eigen::Index n = static_cast<Eigen::Index>(interior.size());
  carried.edges.resize(n, 2);
  carried.leaders.resize(n, 2);
  carried.weights.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    carried.edges.row(i) = following.edges.row(interior[i]);
    carried.leaders.row(i) = following.leaders.row(interior[i]);
    carried.weights(i) = following.weights(interior[i]);
  }
  return carried;
}

namespace {

// The ids in the comma-separated list `spec` of `what`s ("face", "edge"), each in 1..count, in the
// list's order (sorted_ids sorts them and drops repeats).
std::vector<int> id_list(const std::string& spec, int count, const std::string& what) {
  std::vector<int> out;
  std::stringstream list(spec);
  std::string item;
  while (std::getline(list, item, ',')) {
    const int id = parse_id(spec, item);
    if (id < 1 || id > count)
      bad_faces(spec, what + " " + item + " does not exist (the model has " + what + "s 1.." + std::to_string(count) + ")");
    out.push_back(id);
  }
  return out;
}

std::vector<int> sorted_ids(const std::string& spec, std::vector<int> ids, const std::string& what) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  if (ids.empty()) bad_faces(spec, "no " + what + " to grow layers on");
  return ids;
}

}  // namespace

std::vector<int> boundary_layer_faces(const std::string& spec, const CadModel& cad) {
  const int faces = cad.info.faces;
  std::vector<int> out;
  if (spec == "all") {
    for (int f = 1; f <= faces; ++f)
      if (face_solids(cad, f).size() == 1) out.push_back(f);
  } else if (spec.rfind("solid:", 0) == 0) {
    const int solid = parse_id(spec, spec.substr(6));
    if (solid < 1 || solid > cad.info.solids) bad_faces(spec, "the model has solids 1.." + std::to_string(cad.info.solids));
    for (int f = 1; f <= faces; ++f) {
      const auto solids = face_solids(cad, f);
      if (solids.size() == 1 && solids[0] == solid) out.push_back(f);
    }
  } else {
    out = id_list(spec, faces, "face");
  }
  return sorted_ids(spec, out, "face");
}

std::vector<int> boundary_layer_edges(const std::string& spec, const CadModel& cad) {
  std::vector<int> out;
  if (spec == "all")
    for (int e = 1; e <= cad.info.edges; ++e) out.push_back(e);
  else
    out = id_list(spec, cad.info.edges, "edge");
  return sorted_ids(spec, out, "edge");
}

TetMesh mesh_with_boundary_layer(const SurfaceMesh& surface, const std::vector<std::vector<int>>& face_solids,
                                 const PipelineOptions& options, const VolumeOptions& volume_options,
                                 PipelineResult* result, CarriedEdges* following, const Log& log) {
  BoundaryLayerOptions o = options.boundary_layer;
  o.faces = boundary_layer_faces(options.boundary_layer_faces, result->cad);
  o.first_height /= result->mesh_unit.scale_from_file;
  o.thickness /= result->mesh_unit.scale_from_file;
  const BoundaryLayer layer = extrude_boundary_layer(surface, face_solids, o, log);
  std::vector<int> core_to_layer;
  const SurfaceMesh core = core_surface(surface, layer, &core_to_layer);
  const TetMesh core_mesh = mesh_volume(core, face_solids, volume_options, log);
  TetMesh m = join_layer_and_core(surface, layer, core_mesh, core_to_layer, &result->tet_layer);
  const int vs = static_cast<int>(surface.vertices.rows());
  project_side_nodes(result->cad, layer, vs, &m);
  const Eigen::Index inverted = (tet_volumes(m.vertices, m.tets).array() <= 0).count();
  CURVEMESH_VERIFY(inverted == 0, Stage::volume, ExitCode::meshing,
                   "boundary layer: " << inverted << " tet(s) fold once the layer's side nodes are on the CAD");

  BoundaryLayerReport r;
  r.faces = o.faces;
  r.layers = o.layers;
  r.growth = o.growth;
  r.first_height = layer.heights.front();
  for (double h : layer.heights) r.thickness += h;
  r.columns = static_cast<long long>(layer.column_base.size());
  r.side_columns = layer.side_columns;
  r.layer_tets = layer.tets.rows();
  r.prisms = r.layer_tets / 3;
  r.core_tets = core_mesh.tets.rows();
  r.shrunk = layer.shrunk;
  r.region = result->cad.info.solids + 1;
  measure_columns(surface, layer, m, &r);
  result->output_tet_group = m.tet_region;
  for (Eigen::Index t = 0; t < layer.tets.rows(); ++t) result->output_tet_group(t) = r.region;
  result->output_region_names[r.region] = "boundary_layer";
  log.info("volume: boundary layer of " + std::to_string(r.layers) + " layers on " + std::to_string(r.faces.size()) +
           " face(s): " + std::to_string(r.columns) + " columns (" + std::to_string(r.side_columns) + " on side faces), " +
           std::to_string(r.prisms) + " prisms; thickness " + fixed(r.min_thickness, 6) + " .. " + fixed(r.max_thickness, 6) +
           " (asked " + fixed(r.thickness, 6) + "), first-layer aspect ratio min " + fixed(r.min_first_aspect, 1) +
           ", median " + fixed(r.median_first_aspect, 1) + "; " + std::to_string(r.lowered_columns) + " column(s) lowered" +
           (r.shrunk.empty() ? std::string() : ":" + shrink_line(r.shrunk)));
  result->boundary_layer = std::move(r);
  *following = layer_edges_following_their_base(surface, layer, m);
  return m;
}

}  // namespace curvemesh::pipeline_detail
