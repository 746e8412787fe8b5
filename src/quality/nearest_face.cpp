#include "curvemesh/quality/nearest_face.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/core/parallel.h"

namespace curvemesh {

FaceBoxes face_boxes(const CadModel& model) {
  CURVEMESH_VERIFY(model.occt, Stage::quality, ExitCode::curving, "nearest face: empty CAD model");
  const int nf = model.info.faces;
  FaceBoxes boxes;
  boxes.lo.resize(nf, 3);
  boxes.hi.resize(nf, 3);
  const double pad = 1e-7 * std::max(model.info.bbox_diagonal, 1e-300);
  for (int f = 1; f <= nf; ++f) {
    const Eigen::AlignedBox3d box = face_bounding_box(model, f);
    CURVEMESH_VERIFY(!box.isEmpty(), Stage::quality, ExitCode::curving, "nearest face: face " << f << " has no box");
    boxes.lo.row(f - 1) = (box.min().array() - pad).transpose();
    boxes.hi.row(f - 1) = (box.max().array() + pad).transpose();
  }
  return boxes;
}

namespace {

double box_distance(const FaceBoxes& b, Eigen::Index f, const Eigen::Vector3d& p) {
  double s = 0;
  for (int k = 0; k < 3; ++k) {
    const double d = std::max({b.lo(f, k) - p(k), 0.0, p(k) - b.hi(f, k)});
    s += d * d;
  }
  return std::sqrt(s);
}

}  // namespace

NearestFacePoint nearest_face_point(const CadModel& model, const FaceBoxes& boxes, const Eigen::Vector3d& p,
                                    int hint) {
  const Eigen::Index nf = boxes.lo.rows();
  NearestFacePoint best;
  best.distance = std::numeric_limits<double>::infinity();
  if (nf == 0) return best;
  const auto try_face = [&](int face) {
    const FacePoint q = project_to_face(model, face, p);
    if (q.distance < best.distance || (q.distance == best.distance && face < best.face)) {
      best.face = face;
      best.distance = q.distance;
      best.point = q.point;
    }
  };
  if (hint >= 1 && hint <= nf) try_face(hint);

  std::vector<std::pair<double, int>> order(static_cast<std::size_t>(nf));
  for (Eigen::Index f = 0; f < nf; ++f) order[f] = {box_distance(boxes, f, p), static_cast<int>(f + 1)};
  std::sort(order.begin(), order.end());
  for (const auto& [lower, face] : order) {
    if (lower > best.distance) break;  // every remaining face is farther than its box
    if (face != hint) try_face(face);
  }
  return best;
}

FidelityReport nearest_face_fidelity(const CadModel& model, const Points& nodes, const TriangleNodes& triangles,
                                     const FidelityOptions& options) {
  const Eigen::Index nn = nodes.rows(), nf = triangles.rows();
  const int cols = static_cast<int>(triangles.cols());
  CURVEMESH_VERIFY(options.sample_degree >= 3, Stage::quality, ExitCode::usage,
                   "nearest face fidelity: sample_degree=" << options.sample_degree << " must be >= 3");
  CURVEMESH_VERIFY(nf == 0 || cols == 3 || cols == 6, Stage::quality, ExitCode::usage,
                   "nearest face fidelity: triangles need 3 or 6 columns, not " << cols);
  if (nf > 0) {
    CURVEMESH_VERIFY(triangles.minCoeff() >= 0 && triangles.maxCoeff() < nn, Stage::quality, ExitCode::curving,
                     "nearest face fidelity: triangle node index out of range");
  }
  const FaceBoxes boxes = face_boxes(model);

  FidelityReport r;
  r.node_distance = Eigen::VectorXd::Zero(nn);
  r.triangle_curved_deviation = Eigen::VectorXd::Zero(nf);
  r.triangle_straight_deviation = Eigen::VectorXd::Zero(nf);

  std::vector<char> on_boundary(static_cast<std::size_t>(nn), 0);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < cols; ++k) on_boundary[triangles(f, k)] = 1;
  std::vector<int> measured;
  for (Eigen::Index i = 0; i < nn; ++i)
    if (on_boundary[i]) measured.push_back(static_cast<int>(i));

  parallel_for(static_cast<long long>(measured.size()), options.threads, [&](long long begin, long long end) {
    for (long long k = begin; k < end; ++k) {
      const int i = measured[k];
      r.node_distance(i) = nearest_face_point(model, boxes, nodes.row(i).transpose()).distance;
    }
  }, 32);  // CAD projections: a few dozen per chunk balance the threads

  const auto samples = triangle_sample_points(options.sample_degree);
  parallel_for(nf, options.threads, [&](long long begin, long long end) {
    for (long long f = begin; f < end; ++f) {
      Eigen::Matrix<double, 6, 3> x = Eigen::Matrix<double, 6, 3>::Zero();
      for (int k = 0; k < cols; ++k) x.row(k) = nodes.row(triangles(f, k));
      int hint = 0;  // the previous sample's face, inside this triangle only (deterministic)
      double curved = 0, straight = 0;
      for (Eigen::Index s = 0; s < samples.rows(); ++s) {
        const Eigen::Vector3d l = samples.row(s).transpose();
        const Eigen::Vector3d flat = straight_triangle_point(x, l), bent = p2_triangle_point(x, l);
        const NearestFacePoint ps = nearest_face_point(model, boxes, flat, hint);
        hint = ps.face;
        straight = std::max(straight, ps.distance);
        curved = cols == 6 ? std::max(curved, nearest_face_point(model, boxes, bent, hint).distance) : straight;
      }
      r.triangle_curved_deviation(f) = curved;
      r.triangle_straight_deviation(f) = straight;
    }
  }, 32);

  summarize_fidelity(r, measured, model.info.bbox_diagonal);
  return r;
}

}  // namespace curvemesh
