// Robust real roots of polynomials of degree <= 3 on an interval.
//
// A cubic is given by its monomial coefficients c = {c0, c1, c2, c3}: p(t) = c0 + c1 t + c2 t^2 + c3 t^3.
// Any of the leading coefficients may be zero (quadratic, linear, constant) or tiny/huge.
//
// Method (no sampling grid): the critical points of p (roots of the quadratic p', by the stable
// "citardauq" formula on scaled coefficients, then Newton-polished) split the interval into pieces
// on which p is monotone. A piece holds a root iff p changes sign between its ends; that root is
// found by safeguarded Newton iteration inside a sign-checked bracket until the bracket is two
// adjacent doubles. A critical point where |p| is below the evaluation error bound
// (8 eps * sum |c_i| t^i) counts as a root: that is how tangential (double) roots are caught.
#pragma once

#include <array>

namespace curvemesh {

using Cubic = std::array<double, 4>;  // c0 + c1 t + c2 t^2 + c3 t^3

/// p(t) by Horner's rule.
double eval_cubic(const Cubic& c, double t);
/// p'(t).
double eval_cubic_derivative(const Cubic& c, double t);

/// Real roots of p in [lo, hi] (lo <= hi), ascending, each root reported once (a double or triple
/// root once). Writes them to `roots`, returns how many (0..3). If p is identically zero, returns 0.
int real_roots(const Cubic& c, double lo, double hi, std::array<double, 3>& roots);

/// The first crossing of p(t) = level on (0, t_max], bracketed to double resolution.
/// `found` is false when p(t) > level on all of [0, t_max] (then before = at = t_max).
/// Otherwise p(before) > level (computed) and `at` is the next double after `before`
/// with p(at) <= level, or the point of a tangential touch.
/// Precondition p(0) > level; if p(0) <= level, returns {found = true, before = 0, at = 0}.
struct Crossing {
  bool found = false;
  double before = 0;
  double at = 0;
};
Crossing bracket_first_crossing(const Cubic& c, double level, double t_max);

/// The smallest t in (0, t_max] where p(t) = level, given p(0) > level; t_max if there is none.
/// Equals bracket_first_crossing(c, level, t_max).at.
double first_crossing(const Cubic& c, double level, double t_max);

}  // namespace curvemesh
