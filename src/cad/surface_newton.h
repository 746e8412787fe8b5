// Internal to the cad module (the surface module uses it too): the foot of a point on a
// parametric surface by Newton's method. It is the local step of project_to_face and the
// projection of the surface mesher (FaceGeometry::project).
#pragma once

#include <gp_Pnt.hxx>
#include <gp_Vec.hxx>

#include <Eigen/Dense>
#include <cmath>

#include "cad/occt_model.h"

namespace curvemesh::cad_detail {

struct SurfaceFoot {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // S(uv)
  double distance = 0;                               // |point - p|
  /// A step moved the point by <= tol (or was small, FootSearch::step_scale), or no step along Newton's direction lowered the distance
  /// (a numerical minimum, possibly one where `fit` stops the iterate). False: out of iterations,
  /// or a non-finite step.
  bool converged = false;
};

/// How newton_foot steps and stops.
struct FootSearch {
  int max_iterations = 40;
  /// A step that moves the point by at most this (model units) ends the search.
  double tol = 0;
  /// When set (> 0), a step (du, dv) with |(du, dv) .* step_scale| < step_tol_rel x
  /// (sqrt(|S_u|^2 + |S_v|^2) + |S - p|) at the point it starts from also ends it (a test on the
  /// step itself, before S is evaluated at its end; step_scale: typical |S_u|, |S_v| of the face).
  Eigen::Vector2d step_scale = Eigen::Vector2d::Zero();
  double step_tol_rel = 0;
  /// Newton's Hessian of f, with the curvature terms (r . S_uu, ...) when it is then positive
  /// definite; false: Gauss-Newton's JᵀJ only (needs first derivatives only).
  bool second_order = true;
  /// Backtrack (30 halvings) until f does not increase; a step that cannot is a numerical minimum.
  /// False: the full step is taken.
  bool line_search = true;
  /// The line search's full step is evaluated with its derivatives, kept when accepted (one
  /// evaluation per iteration instead of two, for evaluators where Value costs nearly a D2).
  bool derivatives_at_full_step = false;
  /// A step whose first-order movement |S_u du + S_v dv| is at most small_step_rel x |S - p| ends
  /// the search before it is taken (converged). Stopping short of the foot by m changes the
  /// distance by ~m^2 / (2 |S - p|), i.e. by <= small_step_rel^2 / 2 relative (a point on the
  /// surface still converges to round-off). Without it such a step is evaluated and, where
  /// round-off makes it ascend, backtracked to nothing.
  bool stop_before_small_step = false;
  double small_step_rel = 0;
};

/// Foot of `p` on surface S, searched from `uv`: (Gauss-)Newton steps on f(u,v) = |S(u,v) - p|^2,
/// the 2x2 system regularised by 1e-12 x trace(JᵀJ).
///  - `surface`: anything with OCCT's const D1/D2(u, v, P, Su, Sv[, Suu, Svv, Suv]) and Value(u, v)
///    (a Geom_Surface, a BRepAdaptor_Surface); the caller serialises evaluators that are not
///    thread-safe.
///  - `fit(uv) -> uv`: maps the start and every trial point into the admissible parameters (a
///    face's uv box, periodic parameters wrapped); identity for an unbounded search.
/// Returns the last iterate, whether or not it converged (never a non-finite uv).
template <class Surface, class Fit>
SurfaceFoot newton_foot(const Surface& surface, const Eigen::Vector3d& p, Eigen::Vector2d uv,
                        const FootSearch& search, const Fit& fit) {
  gp_Pnt S;
  gp_Vec Su, Sv, Suu, Svv, Suv;
  auto evaluate = [&](const Eigen::Vector2d& q) {
    if (search.second_order) surface.D2(q.x(), q.y(), S, Su, Sv, Suu, Svv, Suv);
    else surface.D1(q.x(), q.y(), S, Su, Sv);
    return to_eigen(S);
  };
  uv = fit(uv);
  Eigen::Vector3d x = evaluate(uv);
  double f = (x - p).squaredNorm();
  SurfaceFoot out;
  for (int it = 0; it < search.max_iterations; ++it) {
    const Eigen::Vector3d r = p - x, su = to_eigen(Su), sv = to_eigen(Sv);
    const double a = su.dot(su), b = su.dot(sv), c = sv.dot(sv);
    double huu = a, huv = b, hvv = c;
    if (search.second_order) {
      const double cu = huu - r.dot(to_eigen(Suu)), cv = hvv - r.dot(to_eigen(Svv));
      const double cuv = huv - r.dot(to_eigen(Suv));
      if (cu > 0 && cu * cv - cuv * cuv > 0) huu = cu, huv = cuv, hvv = cv;
    }
    const double reg = 1e-12 * (a + c) + 1e-300;
    const double det = (huu + reg) * (hvv + reg) - huv * huv;
    if (!(det > 0)) break;
    const double ru = su.dot(r), rv = sv.dot(r);
    const Eigen::Vector2d step(((hvv + reg) * ru - huv * rv) / det, ((huu + reg) * rv - huv * ru) / det);
    if (!step.allFinite()) break;
    if (search.stop_before_small_step &&
        (step.x() * su + step.y() * sv).norm() <= search.small_step_rel * r.norm()) {
      out.converged = true;
      break;
    }
    const bool small_step = search.step_scale.x() > 0 &&
                            step.cwiseProduct(search.step_scale).norm() < search.step_tol_rel * (std::sqrt(a + c) + r.norm());
    Eigen::Vector2d cand;
    Eigen::Vector3d xc;  // S(cand)
    bool evaluated = false;  // S and its derivatives already at cand
    if (search.line_search) {
      bool accepted = false;
      double t = 1;
      for (int k = 0; k < 30; ++k, t *= 0.5) {
        cand = fit(Eigen::Vector2d(uv + t * step));
        evaluated = k == 0 && search.derivatives_at_full_step;
        xc = evaluated ? evaluate(cand) : to_eigen(surface.Value(cand.x(), cand.y()));
        if ((xc - p).squaredNorm() <= f) {
          accepted = true;
          break;
        }
      }
      if (!accepted) {  // no descent left: at the (numerical) minimum
        out.converged = true;
        break;
      }
    }
    uv = search.line_search ? cand : fit(Eigen::Vector2d(uv + step));
    const Eigen::Vector3d previous = x;
    x = evaluated ? xc : evaluate(uv);
    f = (x - p).squaredNorm();
    if (small_step || ((search.line_search ? xc : x) - previous).norm() <= search.tol) {
      out.converged = true;
      break;
    }
  }
  out.uv = uv;
  out.point = x;
  out.distance = std::sqrt(f);
  return out;
}

}  // namespace curvemesh::cad_detail
