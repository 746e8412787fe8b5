#include "curvemesh/core/polynomial.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace curvemesh {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Horner evaluation error bound (a few rounding errors per term).
double eval_tolerance(const Cubic& c, double level, double t) {
  const double a = std::abs(t);
  return 8 * kEps * (std::abs(c[0]) + std::abs(level) + a * (std::abs(c[1]) + a * (std::abs(c[2]) + a * std::abs(c[3]))));
}

// Doubles mapped to integers in the same order (so bisection on the keys ends on adjacent doubles).
std::int64_t order_key(double x) {
  std::int64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return bits >= 0 ? bits : std::numeric_limits<std::int64_t>::min() - bits;
}
double from_key(std::int64_t key) {
  const std::int64_t bits = key >= 0 ? key : std::numeric_limits<std::int64_t>::min() - key;
  double x;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

// Critical points of p strictly inside (lo, hi), ascending; returns how many (0..2).
int critical_points(const Cubic& c, double lo, double hi, double out[2]) {
  double a = 3 * c[3], b = 2 * c[2], cc = c[1];
  const double scale = std::max({std::abs(a), std::abs(b), std::abs(cc)});
  if (scale == 0 || !std::isfinite(scale)) return 0;
  a /= scale, b /= scale, cc /= scale;
  double r[2];
  int n = 0;
  if (a == 0) {
    if (b != 0) r[n++] = -cc / b;
  } else {
    const double disc = b * b - 4 * a * cc;
    if (disc >= 0) {
      const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
      if (q != 0) {
        r[n++] = q / a;
        r[n++] = cc / q;
      } else {
        r[n++] = 0;  // b = 0 and disc = 0: cc = 0, double critical point at 0
      }
    } else if (disc > -16 * kEps * (b * b + 4 * std::abs(a * cc))) {
      r[n++] = -b / (2 * a);  // near-double critical point lost to rounding: split there anyway
    }
  }
  int m = 0;
  for (int i = 0; i < n; ++i) {
    double t = r[i];
    for (int it = 0; it < 3 && std::isfinite(t); ++it) {  // Newton polish on p'
      const double d1 = eval_cubic_derivative(c, t);
      const double d2 = 2 * c[2] + 6 * c[3] * t;
      if (d2 == 0) break;
      const double next = t - d1 / d2;
      if (!std::isfinite(next) || std::abs(eval_cubic_derivative(c, next)) >= std::abs(d1)) break;
      t = next;
    }
    if (std::isfinite(t) && t > lo && t < hi) out[m++] = t;
  }
  if (m == 2) {
    if (out[0] > out[1]) std::swap(out[0], out[1]);
    if (out[0] == out[1]) m = 1;
  }
  return m;
}

// Given sign(p(lo)) = s != 0 and hi where p has left that sign (p(hi) * s <= 0, or hi is a
// tangential touch), returns adjacent doubles (before, at) with p(before) * s > 0 and `at`
// the first double that is "crossed" (p * s <= 0) or `at` = hi.
// p is compared with `level` after evaluation, so signs agree with a caller's own eval_cubic(c, t) > level.
void refine(const Cubic& c, double level, double s, double lo, double hi, double& before, double& at) {
  auto crossed = [&](double t) { return s * (eval_cubic(c, t) - level) <= 0; };
  // Safeguarded Newton: shrinks the bracket quickly to a few doubles.
  double x = 0.5 * (lo + hi);
  for (int it = 0; it < 60; ++it) {
    const double f = eval_cubic(c, x) - level;
    if (s * f <= 0) hi = x; else lo = x;
    const double df = eval_cubic_derivative(c, x);
    double next = (df != 0) ? x - f / df : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next == x || next == lo || next == hi) break;
    // Newton converges one-sidedly; probe just past the estimate to close the other side.
    const double step = std::abs(next - x);
    x = next;
    if (step < 1e3 * kEps * std::max(std::abs(x), std::numeric_limits<double>::min())) {
      const double probe_lo = std::max(lo, x - 2 * step), probe_hi = std::min(hi, x + 2 * step);
      if (probe_lo > lo && !crossed(probe_lo)) lo = probe_lo;
      if (probe_hi < hi && crossed(probe_hi)) hi = probe_hi;
      break;
    }
  }
  // Finish by bisection on the ordered bit patterns: at most 64 steps, ends on adjacent doubles.
  std::int64_t klo = order_key(lo), khi = order_key(hi);
  while (khi - klo > 1) {
    const std::int64_t kmid = (klo >> 1) + (khi >> 1) + (klo & khi & 1);
    if (crossed(from_key(kmid))) khi = kmid; else klo = kmid;
  }
  before = from_key(klo);
  at = from_key(khi);
}

}  // namespace

double eval_cubic(const Cubic& c, double t) { return ((c[3] * t + c[2]) * t + c[1]) * t + c[0]; }

double eval_cubic_derivative(const Cubic& c, double t) { return (3 * c[3] * t + 2 * c[2]) * t + c[1]; }

int real_roots(const Cubic& c, double lo, double hi, std::array<double, 3>& roots) {
  if (c[0] == 0 && c[1] == 0 && c[2] == 0 && c[3] == 0) return 0;
  if (!(lo <= hi)) return 0;
  double pts[4];
  int np = 0;
  pts[np++] = lo;
  double crit[2];
  const int nc = critical_points(c, lo, hi, crit);
  for (int i = 0; i < nc; ++i) pts[np++] = crit[i];
  if (hi > lo) pts[np++] = hi;
  double val[4];
  bool zero[4];
  for (int i = 0; i < np; ++i) {
    val[i] = eval_cubic(c, pts[i]);
    const bool interior = i > 0 && i + 1 < np;
    zero[i] = val[i] == 0 || (interior && std::abs(val[i]) <= eval_tolerance(c, 0.0, pts[i]));
  }
  int n = 0;
  auto push = [&](double r) {
    if (n == 0 || roots[n - 1] != r) roots[n++] = r;
  };
  for (int i = 0; i < np; ++i) {
    if (i > 0 && !zero[i - 1] && !zero[i] && (val[i - 1] > 0) != (val[i] > 0)) {
      double before, at;
      refine(c, 0.0, val[i - 1] > 0 ? 1.0 : -1.0, pts[i - 1], pts[i], before, at);
      push(std::abs(eval_cubic(c, at)) <= std::abs(eval_cubic(c, before)) ? at : before);
    }
    if (zero[i]) push(pts[i]);
  }
  return n;
}

Crossing bracket_first_crossing(const Cubic& c, double level, double t_max) {
  if (!(c[0] > level)) return {true, 0.0, 0.0};
  if (!(t_max > 0)) return {false, t_max, t_max};
  double pts[4];
  int np = 0;
  pts[np++] = 0;
  double crit[2];
  const int nc = critical_points(c, 0, t_max, crit);
  for (int i = 0; i < nc; ++i) pts[np++] = crit[i];
  pts[np++] = t_max;
  for (int i = 1; i < np; ++i) {
    const double v = eval_cubic(c, pts[i]) - level;
    const bool interior = i + 1 < np;
    if (v <= 0 || (interior && v <= eval_tolerance(c, level, pts[i]))) {
      Crossing out;
      out.found = true;
      refine(c, level, 1.0, pts[i - 1], pts[i], out.before, out.at);
      return out;
    }
  }
  return {false, t_max, t_max};
}

double first_crossing(const Cubic& c, double level, double t_max) {
  return bracket_first_crossing(c, level, t_max).at;
}

}  // namespace curvemesh
