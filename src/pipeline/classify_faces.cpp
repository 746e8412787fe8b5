// The boundary triangles of a mesh made elsewhere, each on its CAD face (classify_mesh.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/core/parallel.h"
#include "curvemesh/core/tet_faces.h"
#include "pipeline/classify_mesh.h"

namespace curvemesh::pipeline_detail {
namespace {

using Eigen::Vector3d;

double longest_edge(const Points& nodes, const int* t) {
  double h = 0;
  for (int k = 0; k < 3; ++k) h = std::max(h, (node(nodes, t[k]) - node(nodes, t[(k + 1) % 3])).norm());
  return h;
}

// The distances of triangle `t`'s centroid and nodes to CAD face `face` (the nodes projected from
// the centroid's uv, which goes to `uv`), each the nearest point of the face: for messages.
struct Distances {
  double centroid = 0;
  std::array<double, 3> nodes{};
};
Distances distances(const CadModel& cad, int face, const Points& nodes, const int* t, Eigen::Vector2d* uv) {
  const Vector3d c = (node(nodes, t[0]) + node(nodes, t[1]) + node(nodes, t[2])) / 3;
  const FacePoint fc = project_to_face(cad, face, c);
  *uv = fc.uv;
  Distances d;
  d.centroid = fc.distance;
  for (int k = 0; k < 3; ++k) {
    // From the centroid's uv Newton may end in a local minimum (across a seam): then a global search.
    const Vector3d x = node(nodes, t[k]);
    d.nodes[k] = project_to_face(cad, face, x, &fc.uv).distance;
    if (d.nodes[k] > 1e-9 * cad.info.bbox_diagonal) d.nodes[k] = std::min(d.nodes[k], project_to_face(cad, face, x).distance);
  }
  return d;
}

// The projection of `x` onto `face`, searched from `guess`; when that lands beyond `tolerance`,
// also the global search (a local foot is only an upper bound of the distance: the exact one
// matters up to the tolerance).
FacePoint project_within(const CadModel& cad, int face, const Vector3d& x, const Eigen::Vector2d& guess,
                         double tolerance) {
  FacePoint p = project_to_face(cad, face, x, &guess);
  if (!(p.distance <= tolerance)) {
    const FacePoint global = project_to_face(cad, face, x);
    if (global.distance < p.distance) p = global;
  }
  return p;
}

// How far triangle `t` is from CAD face `face`, in units of its tolerances (<= 1: on it): its
// nodes to the face, and its centroid to the face's untrimmed surface (the sagitta of the facet).
// The centroid's distance to the trimmed face can be larger though the triangle lies on the face:
// a wall triangle whose straight edge cuts the convex section of a wing through the wall has its
// centroid in the wall's hole, as near the wing's face as the wall's. Above 1 the value may be a
// lower bound: the search stops at the first node or centroid that does not fit (node 0 first,
// whose foot starts the others': most candidate faces are rejected by one projection).
double misfit(const CadModel& cad, int face, double cad_tolerance, const Points& nodes, const int* t,
              const std::vector<double>& h, Eigen::Vector2d* uv) {
  const auto node_tolerance = [&](int k) { return std::max(kNodeTolerance * h[t[k]], kCadToleranceFactor * cad_tolerance); };
  const FacePoint first = project_to_face(cad, face, node(nodes, t[0]));
  double worst = first.distance / node_tolerance(0);
  if (!(worst <= 1)) return worst;
  const double centroid_tolerance = kCentroidTolerance * longest_edge(nodes, t);
  const Vector3d c = (node(nodes, t[0]) + node(nodes, t[1]) + node(nodes, t[2])) / 3;
  const FacePoint fc = project_within(cad, face, c, first.uv, centroid_tolerance);
  *uv = fc.uv;
  if (!(fc.distance <= centroid_tolerance)) return std::max(worst, fc.distance / centroid_tolerance);
  const double sagitta = std::min(fc.distance, project_to_surface(cad, face, c, fc.uv).distance);
  worst = std::max(worst, sagitta / centroid_tolerance);
  for (int k = 1; k < 3 && worst <= 1; ++k)
    worst = std::max(worst, project_within(cad, face, node(nodes, t[k]), fc.uv, node_tolerance(k)).distance / node_tolerance(k));
  return worst;
}

struct Fit {
  int face = 0;
  double misfit = std::numeric_limits<double>::infinity();
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  bool by_tag = false;
};

// Per CAD face: its box, and its OpenCASCADE tolerance (face_tolerance).
struct FaceBounds {
  std::vector<Eigen::AlignedBox3d> box;
  std::vector<double> tolerance;
};

Fit classify_one(const CadModel& cad, const FaceBounds& bounds, const Points& nodes, const int* t,
                 const std::vector<double>& h, int hint) {
  const auto& boxes = bounds.box;
  Fit best;
  if (hint >= 1 && hint <= cad.info.faces) {
    best.face = hint;
    best.misfit = misfit(cad, hint, bounds.tolerance[hint - 1], nodes, t, h, &best.uv);
    best.by_tag = true;
    if (best.misfit <= 1) return best;
    best.by_tag = false;
  }
  Eigen::AlignedBox3d box;
  for (int k = 0; k < 3; ++k) box.extend(node(nodes, t[k]));
  const double margin = kCentroidTolerance * longest_edge(nodes, t);
  for (int f = 1; f <= cad.info.faces; ++f) {
    if (f == hint || boxes[f - 1].isEmpty()) continue;
    Eigen::AlignedBox3d grown = boxes[f - 1];
    grown.min().array() -= margin;
    grown.max().array() += margin;
    if (!grown.contains(box)) continue;
    Fit fit;
    fit.face = f;
    fit.misfit = misfit(cad, f, bounds.tolerance[f - 1], nodes, t, h, &fit.uv);
    if (fit.misfit < best.misfit) best = fit;
  }
  return best;
}

}  // namespace

std::string point_text(const Vector3d& p) {
  std::ostringstream os;
  os << "(" << p(0) << ", " << p(1) << ", " << p(2) << ")";
  return os.str();
}

CandidateFaces candidate_faces(const Tets& tets, const Tags& group) {
  const TetFaces matched = match_tet_faces(tets);
  CURVEMESH_VERIFY(matched.overshared.empty(), Stage::volume, ExitCode::input,
                   "the input mesh is not a manifold: a triangle is a face of "
                       << (matched.overshared.empty() ? 0 : matched.overshared[0].second) << " tetrahedra");
  CandidateFaces out;
  std::vector<std::array<int, 3>> tris;
  for (const TetFace& f : matched.faces)
    if (f.tet[1] < 0 || group(f.tet[0]) != group(f.tet[1])) {
      const int* local = kTetFaceOut[f.local[0]];
      tris.push_back({tets(f.tet[0], local[0]), tets(f.tet[0], local[1]), tets(f.tet[0], local[2])});
      out.inside.push_back(f.tet[0]);
      out.outside.push_back(f.tet[1]);
    }
  out.tris.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (size_t f = 0; f < tris.size(); ++f)
    for (int k = 0; k < 3; ++k) out.tris(static_cast<Eigen::Index>(f), k) = tris[f][static_cast<size_t>(k)];
  return out;
}

std::vector<double> local_edge_length(const Points& nodes, const Tris& tris) {
  std::vector<double> sum(static_cast<size_t>(nodes.rows()), 0.0);
  std::vector<int> count(static_cast<size_t>(nodes.rows()), 0);
  for (Eigen::Index f = 0; f < tris.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = tris(f, k), b = tris(f, (k + 1) % 3);
      const double length = (node(nodes, a) - node(nodes, b)).norm();
      sum[a] += length, sum[b] += length;
      ++count[a], ++count[b];
    }
  for (size_t v = 0; v < sum.size(); ++v) sum[v] = count[v] > 0 ? sum[v] / count[v] : 0;
  return sum;
}

void check_units(const CadModel& cad, const Points& nodes) {
  Eigen::AlignedBox3d box;
  for (Eigen::Index v = 0; v < nodes.rows(); ++v) box.extend(node(nodes, v));
  const CadInfo& info = cad.info;
  const Eigen::AlignedBox3d cad_box(info.bbox_min, info.bbox_max);
  const double ratio = box.diagonal().norm() / info.bbox_diagonal;
  const double offset = (box.center() - cad_box.center()).norm() / info.bbox_diagonal;
  if (ratio > 0.8 && ratio < 1.25 && offset < 0.1) return;
  std::ostringstream os;
  os << "the input mesh's bounding box " << point_text(box.min()) << " - " << point_text(box.max())
     << " is not the CAD's " << point_text(cad_box.min()) << " - " << point_text(cad_box.max()) << " (diagonal ratio "
     << ratio << "): the mesh must be in the CAD file's unit (" << info.units
     << "; Gmsh writes meshes of STEP files in mm unless Geometry.OCCTargetUnit says otherwise)";
  reject(os.str());
}

FaceClassification classify_faces(const CadModel& cad, const Points& nodes, const Tris& tris,
                                  const std::vector<double>& h, const std::vector<int>& hint, int threads) {
  FaceBounds bounds;
  for (int f = 1; f <= cad.info.faces; ++f) {
    bounds.box.push_back(face_bounding_box(cad, f));
    bounds.tolerance.push_back(face_tolerance(cad, f));
  }
  const long long n = tris.rows();
  std::vector<Fit> fits(static_cast<size_t>(n));
  auto classify = [&](const std::vector<int>& hints, const std::vector<char>& redo) {
    parallel_for(n, threads, [&](long long begin, long long end) {
      for (long long f = begin; f < end; ++f)
        if (redo.empty() || redo[f]) fits[f] = classify_one(cad, bounds, nodes, &tris(f, 0), h, hints[f]);
    }, 64);
  };
  classify(hint, {});
  // A tag is a CAD face id only if every triangle of it fits that face: where one does not, the
  // tag does not name our face, and its other triangles are found by projection too.
  std::vector<char> wrong_tag(static_cast<size_t>(cad.info.faces) + 1, 0);
  for (long long f = 0; f < n; ++f)
    if (hint[f] >= 1 && hint[f] <= cad.info.faces && !fits[f].by_tag) wrong_tag[hint[f]] = 1;
  std::vector<char> redo(static_cast<size_t>(n), 0);
  bool any = false;
  for (long long f = 0; f < n; ++f)
    if (fits[f].by_tag && wrong_tag[fits[f].face]) redo[f] = 1, any = true;
  if (any) classify(std::vector<int>(static_cast<size_t>(n), 0), redo);
  FaceClassification out;
  for (long long f = 0; f < n; ++f) {
    const bool ok = fits[f].misfit <= 1;
    out.face.push_back(ok ? fits[f].face : 0);
    out.nearest.push_back(fits[f].face);
    out.misfit.push_back(fits[f].misfit);
    out.centroid_uv.push_back(fits[f].uv);
    out.by_tag.push_back(ok && fits[f].by_tag);
  }
  return out;
}

void check_classified(const CadModel& cad, const Points& nodes, const Tris& tris, const FaceClassification& faces,
                      const std::vector<char>& needed) {
  long long bad = 0, first = -1, n = 0;
  for (size_t f = 0; f < faces.face.size(); ++f) {
    if (!needed[f]) continue;
    ++n;
    if (faces.face[f] == 0 && bad++ == 0) first = static_cast<long long>(f);
  }
  if (bad == 0) return;
  const int* t = &tris(first, 0);
  const Vector3d c = (node(nodes, t[0]) + node(nodes, t[1]) + node(nodes, t[2])) / 3;
  std::ostringstream os;
  os << bad << " of " << n << " boundary triangles of the input mesh lie on no CAD face (within "
     << kNodeTolerance << " x the local edge length at the nodes, or " << kCadToleranceFactor
     << " x the face's own tolerance, " << kCentroidTolerance
     << " x the longest edge at the centroid); the first at " << point_text(c);
  if (faces.nearest[first] > 0) {
    Eigen::Vector2d uv;
    const Distances d = distances(cad, faces.nearest[first], nodes, t, &uv);
    os << ", nearest CAD face " << faces.nearest[first] << " at " << faces.misfit[first]
       << " x the tolerance (its centroid " << d.centroid << " off it, its nodes " << d.nodes[0] << ", "
       << d.nodes[1] << ", " << d.nodes[2] << ")";
  }
  os << " (is the mesh made from this CAD file, in its unit " << cad.info.units << "?)";
  reject(os.str());
}

}  // namespace curvemesh::pipeline_detail
