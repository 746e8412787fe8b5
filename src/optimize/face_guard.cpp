#include "optimize/face_guard.h"

#include <algorithm>
#include <memory>

#include "curvemesh/core/parallel.h"
#include "optimize/node_sweeps.h"

namespace curvemesh {
namespace detail {
namespace {

// The quality stage's samples (FidelityOptions::sample_degree): the same measure, where it looks.
constexpr int kSampleDegree = FidelityOptions{}.sample_degree;

// Triangle f with the trial nodes at their trial positions and parameters.
BoundaryTriangle triangle_at(const GuardView& view, const FaceGuard& guard, int f, const std::vector<TrialNode>& trial) {
  const Eigen::Index n = guard.nodes.cols();
  const bool has_params = view.param.rows() == view.nodes.rows();
  BoundaryTriangle t;
  t.face = guard.face(f);
  t.nodes.resize(n, 3);
  t.node_dim.resize(n);
  t.node_entity.resize(n);
  t.node_param.resize(has_params ? n : 0, 2);
  for (Eigen::Index k = 0; k < n; ++k) {
    const int node = guard.nodes(f, k);
    t.node_dim(k) = guard.node_dim(node);
    t.node_entity(k) = guard.node_entity(node);
    const auto it = std::find_if(trial.begin(), trial.end(), [node](const TrialNode& m) { return m.node == node; });
    const NodeMotion* motion = it != trial.end() ? it->motion : (view.motion[node] ? &*view.motion[node] : nullptr);
    t.nodes.row(k) = it != trial.end() ? Eigen::RowVector3d(it->x.transpose()) : Eigen::RowVector3d(view.nodes.row(node));
    if (has_params)
      t.node_param.row(k) = motion && motion->dim < 3 ? Eigen::RowVector2d(motion->param.transpose())
                                                      : Eigen::RowVector2d(view.param.row(node));
  }
  return t;
}

double curved_deviation(const CadModel& model, const FaceGuard& guard, const BoundaryTriangle& t,
                        std::unique_ptr<FaceProjector>& projector) {
  if (!projector || projector->face() != t.face) projector = std::make_unique<FaceProjector>(model, t.face);
  return boundary_triangle_deviation(model, *projector, t, guard.weights, guard.samples).curved;
}

}  // namespace

template <typename Mesh>
FaceGuard make_face_guard(const CadModel& model, const Mesh& mesh, double growth,
                          const std::vector<std::optional<NodeMotion>>& motion, int threads) {
  FaceGuard guard;
  const Eigen::Index num_nodes = mesh.nodes.rows(), nf = mesh.boundary_triangles.rows();
  if (!(growth > 0) || nf == 0 || mesh.node_dim.size() != num_nodes || mesh.boundary_face.size() != nf) return guard;
  guard.nodes = mesh.boundary_triangles;
  guard.face = mesh.boundary_face;
  guard.node_dim = mesh.node_dim;
  guard.node_entity = mesh.node_entity;
  guard.start.assign(num_nodes + 1, 0);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (Eigen::Index k = 0; k < guard.nodes.cols(); ++k) ++guard.start[guard.nodes(f, k) + 1];
  for (Eigen::Index n = 0; n < num_nodes; ++n) guard.start[n + 1] += guard.start[n];
  guard.triangles.resize(guard.start.back());
  std::vector<int> fill(guard.start.begin(), guard.start.end() - 1);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (Eigen::Index k = 0; k < guard.nodes.cols(); ++k) guard.triangles[fill[guard.nodes(f, k)]++] = static_cast<int>(f);
  guard.weights = triangle_shape_functions(mesh_order(mesh));
  guard.samples = triangle_sample_points(kSampleDegree);
  const double floor = kOnCadTolerance * model.info.bbox_diagonal;
  const GuardView view{mesh.nodes, mesh.node_param, motion};
  std::vector<double> before(nf, 0);
  parallel_for(nf, threads, [&](long long begin, long long end) {
    std::unique_ptr<FaceProjector> projector;  // of the chunk's current face (triangles come face by face)
    for (long long f = begin; f < end; ++f)
      before[f] = curved_deviation(model, guard, triangle_at(view, guard, static_cast<int>(f), {}), projector);
  }, 32);
  const double worst = *std::max_element(before.begin(), before.end());
  guard.bound = std::max(growth * worst, floor);
  return guard;
}

bool keeps_faces(const CadModel& model, const GuardView& view, const std::vector<TrialNode>& trial,
                 const FaceGuard& guard) {
  if (guard.start.empty()) return true;
  std::vector<int> around;
  for (const TrialNode& m : trial)
    around.insert(around.end(), guard.triangles.begin() + guard.start[m.node], guard.triangles.begin() + guard.start[m.node + 1]);
  std::sort(around.begin(), around.end());
  around.erase(std::unique(around.begin(), around.end()), around.end());
  std::unique_ptr<FaceProjector> projector;
  for (const int f : around) {
    if (!(curved_deviation(model, guard, triangle_at(view, guard, f, trial), projector) <= guard.bound)) return false;
  }
  return true;
}

template FaceGuard make_face_guard(const CadModel&, const QuadraticTetMesh&, double,
                                   const std::vector<std::optional<NodeMotion>>&, int);
template FaceGuard make_face_guard(const CadModel&, const HighOrderTetMesh&, double,
                                   const std::vector<std::optional<NodeMotion>>&, int);

}  // namespace detail
}  // namespace curvemesh
