#include "curvemesh/quality/fidelity.h"

#include <algorithm>
#include <cmath>

#include "curvemesh/core/error.h"
#include "core/parallel.h"

namespace curvemesh {

Eigen::Matrix<double, Eigen::Dynamic, 3> triangle_sample_points(int n) {
  Eigen::Matrix<double, Eigen::Dynamic, 3> s((n - 1) * (n - 2) / 2, 3);
  int k = 0;
  for (int i = 1; i < n; ++i)
    for (int j = 1; i + j < n; ++j) s.row(k++) << double(i) / n, double(j) / n, double(n - i - j) / n;
  return s;
}

FidelityReport geometric_fidelity(const CadModel& model, const QuadraticTetMesh& mesh,
                                  const FidelityOptions& options) {
  const Eigen::Index nn = mesh.nodes.rows(), nf = mesh.boundary_triangles.rows();
  CURVEMESH_VERIFY(options.sample_degree >= 3, Stage::quality, ExitCode::usage,
                   "fidelity: sample_degree=" << options.sample_degree << " must be >= 3");
  CURVEMESH_VERIFY(mesh.node_dim.size() == nn && mesh.node_entity.size() == nn && mesh.boundary_face.size() == nf,
                   Stage::quality, ExitCode::curving, "fidelity: node/face tag arrays do not match the mesh sizes");
  if (nf > 0) {
    CURVEMESH_VERIFY(mesh.boundary_triangles.minCoeff() >= 0 && mesh.boundary_triangles.maxCoeff() < nn,
                     Stage::quality, ExitCode::curving, "fidelity: triangle node index out of range");
  }
  const int counts[3] = {model.info.vertices, model.info.edges, model.info.faces};
  for (Eigen::Index i = 0; i < nn; ++i) {
    const int d = mesh.node_dim(i);
    if (d >= 0 && d <= 2) {
      CURVEMESH_VERIFY(mesh.node_entity(i) >= 1 && mesh.node_entity(i) <= counts[d], Stage::quality,
                       ExitCode::curving, "fidelity: node " << i << " on CAD entity " << mesh.node_entity(i)
                                                           << " of dim " << d << ", out of range");
    }
  }
  for (Eigen::Index f = 0; f < nf; ++f) {
    CURVEMESH_VERIFY(mesh.boundary_face(f) >= 1 && mesh.boundary_face(f) <= model.info.faces, Stage::quality,
                     ExitCode::curving, "fidelity: triangle " << f << " on CAD face " << mesh.boundary_face(f)
                                                              << ", out of range");
  }

  FidelityReport r;
  r.node_distance = Eigen::VectorXd::Zero(nn);
  r.triangle_curved_deviation = Eigen::VectorXd::Zero(nf);
  r.triangle_straight_deviation = Eigen::VectorXd::Zero(nf);

  detail::parallel_for(nn, options.threads, [&](long begin, long end, int) {
    for (long i = begin; i < end; ++i) {
      const Eigen::Vector3d p = mesh.nodes.row(i).transpose();
      const int e = mesh.node_entity(i);
      switch (mesh.node_dim(i)) {
        case 0: r.node_distance(i) = (vertex_point(model, e) - p).norm(); break;
        case 1: r.node_distance(i) = project_to_edge(model, e, p).distance; break;
        case 2: r.node_distance(i) = project_to_face(model, e, p).distance; break;
        default: break;
      }
    }
  });

  const auto samples = triangle_sample_points(options.sample_degree);
  detail::parallel_for(nf, options.threads, [&](long begin, long end, int) {
    for (long f = begin; f < end; ++f) {
      const int face = mesh.boundary_face(f);
      Eigen::Matrix<double, 6, 3> x;
      for (int k = 0; k < 6; ++k) x.row(k) = mesh.nodes.row(mesh.boundary_triangles(f, k));
      Eigen::Vector2d guess;
      bool have_guess = false;
      double curved = 0, straight = 0;
      for (Eigen::Index s = 0; s < samples.rows(); ++s) {
        const Eigen::Vector3d l = samples.row(s).transpose();
        const Eigen::Vector3d flat = straight_triangle_point(x, l), bent = p2_triangle_point(x, l);
        const FacePoint pc = project_to_face(model, face, bent, have_guess ? &guess : nullptr);
        guess = pc.uv;
        have_guess = true;
        const FacePoint ps = project_to_face(model, face, flat, &guess);
        curved = std::max(curved, pc.distance);
        straight = std::max(straight, ps.distance);
      }
      r.triangle_curved_deviation(f) = curved;
      r.triangle_straight_deviation(f) = straight;
    }
  });

  std::vector<int> measured;
  for (Eigen::Index i = 0; i < nn; ++i)
    if (mesh.node_dim(i) >= 0 && mesh.node_dim(i) <= 2) measured.push_back(static_cast<int>(i));
  summarize_fidelity(r, measured, model.info.bbox_diagonal);
  return r;
}

Eigen::Vector3d p2_triangle_point(const Eigen::Matrix<double, 6, 3>& x, const Eigen::Vector3d& l) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) p += l(i) * (2 * l(i) - 1) * x.row(i).transpose();
  for (int k = 0; k < 3; ++k) p += 4 * l(kTriEdge[k][0]) * l(kTriEdge[k][1]) * x.row(3 + k).transpose();
  return p;
}

Eigen::Vector3d straight_triangle_point(const Eigen::Matrix<double, 6, 3>& x, const Eigen::Vector3d& l) {
  return (l(0) * x.row(0) + l(1) * x.row(1) + l(2) * x.row(2)).transpose();
}

void summarize_fidelity(FidelityReport& r, const std::vector<int>& measured, double diagonal) {
  const double diag = diagonal > 0 ? diagonal : 1.0;
  const Eigen::Index nf = r.triangle_curved_deviation.size();
  for (const int i : measured) {
    ++r.nodes_checked;
    if (r.node_distance(i) > r.max_node_distance || r.worst_node < 0)
      r.max_node_distance = r.node_distance(i), r.worst_node = i;
  }
  r.triangles_checked = nf;
  double sum_curved = 0, sum_straight = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    if (r.triangle_curved_deviation(f) > r.max_curved_deviation || r.worst_triangle < 0)
      r.max_curved_deviation = r.triangle_curved_deviation(f), r.worst_triangle = static_cast<int>(f);
    r.max_straight_deviation = std::max(r.max_straight_deviation, r.triangle_straight_deviation(f));
    sum_curved += r.triangle_curved_deviation(f);
    sum_straight += r.triangle_straight_deviation(f);
  }
  r.max_node_distance_rel = r.max_node_distance / diag;
  r.max_curved_deviation_rel = r.max_curved_deviation / diag;
  r.max_straight_deviation_rel = r.max_straight_deviation / diag;
  if (nf > 0) {
    r.mean_curved_deviation_rel = sum_curved / nf / diag;
    r.mean_straight_deviation_rel = sum_straight / nf / diag;
  }
}

}  // namespace curvemesh
