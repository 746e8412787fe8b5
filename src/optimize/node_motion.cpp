#include "optimize/node_motion.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>

#include "curvemesh/core/error.h"

namespace curvemesh {
namespace detail {
namespace {

// dS/du, dS/dv (or dC/dt in the first column) by central differences.
Eigen::Matrix<double, 3, 2> parameter_derivatives(const CadModel& model, const NodeMotion& m) {
  Eigen::Matrix<double, 3, 2> d = Eigen::Matrix<double, 3, 2>::Zero();
  if (m.dim == 1) {
    const double h = 1e-7 * std::max(1.0, std::abs(m.range(1) - m.range(0)));
    d.col(0) = (edge_point(model, m.entity, m.param(0) + h) - edge_point(model, m.entity, m.param(0) - h)) / (2 * h);
    return d;
  }
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d h = Eigen::Vector2d::Zero();
    h(k) = 1e-7 * std::max(1.0, std::abs(m.param(k)));
    d.col(k) = (face_point(model, m.entity, m.param + h) - face_point(model, m.entity, m.param - h)) / (2 * h(k));
  }
  return d;
}

}  // namespace

std::optional<NodeMotion> node_motion_at(const CadModel& model, int dim, int entity, const Eigen::Vector3d& x,
                                         double tolerance, const Eigen::Vector2d* guess) {
  NodeMotion m;
  m.dim = dim;
  m.entity = entity;
  if (dim == 3) return m;
  try {
    if (dim == 1) {
      const double t_guess = guess ? (*guess)(0) : 0;
      EdgePoint p = project_to_edge(model, entity, x, guess ? &t_guess : nullptr);
      if (guess && !(p.distance <= tolerance)) p = project_to_edge(model, entity, x);  // a wrong local minimum
      if (!(p.distance <= tolerance)) return std::nullopt;
      m.param(0) = p.t;
      m.range = edge_range(model, entity);
      return m;
    }
    if (dim == 2) {
      FacePoint p = project_to_face(model, entity, x, guess);
      if (guess && !(p.distance <= tolerance)) p = project_to_face(model, entity, x);  // a wrong local minimum
      if (!(p.distance <= tolerance)) return std::nullopt;
      m.param = p.uv;
      return m;
    }
  } catch (const Error&) {
  }
  return std::nullopt;
}

MotionFrame motion_frame(const CadModel& model, const NodeMotion& motion) {
  MotionFrame frame;
  if (motion.dim == 3) {
    frame.derivatives = frame.tangent = Eigen::Matrix3d::Identity();
    return frame;
  }
  frame.tangent = Eigen::MatrixXd(3, 0);
  Eigen::Matrix<double, 3, 2> d;
  try {
    d = parameter_derivatives(model, motion);
  } catch (const Error&) {
    return frame;
  }
  if (motion.dim == 1) {
    frame.derivatives = d.col(0);
    const double length = d.col(0).norm();
    if (length > 0 && std::isfinite(length)) frame.tangent = d.col(0) / length;
    return frame;
  }
  frame.derivatives = d;
  const Eigen::Vector3d u = d.col(0), v = d.col(1);
  if (!(u.cross(v).norm() > 1e-12 * u.norm() * v.norm()) || !u.allFinite() || !v.allFinite()) return frame;
  frame.tangent.resize(3, 2);
  frame.tangent.col(0) = u.normalized();
  frame.tangent.col(1) = (v - v.dot(frame.tangent.col(0)) * frame.tangent.col(0)).normalized();
  return frame;
}

std::optional<Eigen::Vector3d> moved_position(const CadModel& model, const MotionFrame& frame, NodeMotion* motion,
                                              const Eigen::Vector3d& x, const Eigen::Vector3d& step) {
  if (motion->dim == 3) return Eigen::Vector3d(x + step);
  try {
    const Eigen::MatrixXd& d = frame.derivatives;
    Eigen::Vector2d param = motion->param;
    Eigen::Vector3d p;
    if (motion->dim == 1) {
      param(0) += d.col(0).dot(step) / d.col(0).squaredNorm();
      const double lo = std::min(motion->range(0), motion->range(1)), hi = std::max(motion->range(0), motion->range(1));
      if (!(param(0) > lo && param(0) < hi)) return std::nullopt;
      p = edge_point(model, motion->entity, param(0));
    } else {
      const Eigen::Matrix2d gram = d.transpose() * d;
      param += gram.ldlt().solve(d.transpose() * step);
      if (!param.allFinite()) return std::nullopt;
      p = face_point(model, motion->entity, param);
    }
    if (!p.allFinite()) return std::nullopt;
    motion->param = param;
    return p;
  } catch (const Error&) {
    return std::nullopt;
  }
}

bool inside_trimmed_face(const CadModel& model, const NodeMotion& motion) {
  if (motion.dim != 2) return true;
  try {
    return uv_on_face(model, motion.entity, motion.param);
  } catch (const Error&) {
    return false;
  }
}

}  // namespace detail
}  // namespace curvemesh
