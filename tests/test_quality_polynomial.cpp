// Tests of core/polynomial.h (owned by the quality module): first crossings and real roots of
// cubics, against known roots, a dense sampled reference, and degenerate/tangential cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "curvemesh/core/polynomial.h"

using curvemesh::bracket_first_crossing;
using curvemesh::Cubic;
using curvemesh::eval_cubic;
using curvemesh::first_crossing;
using curvemesh::real_roots;

namespace {

// a (t - r1)(t - r2)(t - r3) in monomial form.
Cubic from_roots(double a, double r1, double r2, double r3) {
  return {-a * r1 * r2 * r3, a * (r1 * r2 + r1 * r3 + r2 * r3), -a * (r1 + r2 + r3), a};
}

Cubic scaled(const Cubic& c, double s) { return {c[0] * s, c[1] * s, c[2] * s, c[3] * s}; }

}  // namespace

TEST(Polynomial, KnownSimpleRoots) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> root(-1.0, 2.0), amp(0.1, 10.0);
  int checked = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    double r[3] = {root(rng), root(rng), root(rng)};
    std::sort(r, r + 3);
    if (r[1] - r[0] < 1e-2 || r[2] - r[1] < 1e-2) continue;  // well separated
    double a = amp(rng);
    Cubic c = from_roots(a, r[0], r[1], r[2]);
    if (c[0] <= 0) c = scaled(c, -1);
    if (c[0] == 0) continue;
    double expected = 1.0;
    for (double x : r)
      if (x > 0 && x <= 1.0) { expected = x; break; }
    const double got = first_crossing(c, 0.0, 1.0);
    ASSERT_NEAR(got, expected, 1e-10) << "trial " << trial;
    ++checked;
  }
  EXPECT_GT(checked, 15000);
}

TEST(Polynomial, RandomCubicsAgainstDenseSampling) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coef(-10.0, 10.0);
  const int samples = 20000;
  for (int trial = 0; trial < 2000; ++trial) {
    Cubic c = {std::abs(coef(rng)) + 1e-3, coef(rng), coef(rng), coef(rng)};
    const double level = coef(rng) * 0.1;
    if (c[0] <= level) c[0] = level + 1.0;
    const double t_max = 0.5 + 2.0 * std::abs(coef(rng)) / 10.0;
    // Reference: first sample where p <= level.
    double ref = t_max;
    bool ref_found = false;
    for (int i = 1; i <= samples; ++i) {
      const double t = t_max * i / samples;
      if (eval_cubic(c, t) <= level) { ref = t; ref_found = true; break; }
    }
    const auto cr = bracket_first_crossing(c, level, t_max);
    if (ref_found) {
      ASSERT_TRUE(cr.found) << trial;
      // Never later than the sampled crossing, never earlier than the previous sample unless a
      // dip hides between two samples (then it must really dip).
      ASSERT_LE(cr.at, ref) << trial;
      if (cr.at < ref - t_max / samples) {
        ASSERT_LE(eval_cubic(c, cr.at), level + 1e-12) << trial;
      }
    }
    if (cr.found) {
      ASSERT_GT(eval_cubic(c, cr.before), level) << trial;
      ASSERT_EQ(std::nextafter(cr.before, 2 * t_max), cr.at) << trial;
      ASSERT_LE(eval_cubic(c, cr.at), level + 1e-13) << trial;
      // Before the crossing p stays above level at every sample.
      for (int i = 0; i < samples && t_max * i / samples < cr.before; i += 7)
        ASSERT_GT(eval_cubic(c, t_max * i / samples), level) << trial;
    } else {
      ASSERT_FALSE(ref_found);
      ASSERT_EQ(cr.at, t_max);
    }
  }
}

TEST(Polynomial, DegenerateLeadingCoefficients) {
  EXPECT_EQ(first_crossing({0.5, -1, 0, 0}, 0.0, 1.0), 0.5);              // linear, exact root
  EXPECT_EQ(first_crossing({1.0, 0, -4, 0}, 0.0, 1.0), 0.5);              // quadratic
  EXPECT_EQ(first_crossing({1.0, 0, 0, 0}, 0.0, 1.0), 1.0);               // constant
  EXPECT_FALSE(bracket_first_crossing({1.0, 0, 0, 0}, 0.0, 1.0).found);
  EXPECT_EQ(first_crossing({1.0, 0, 0, -8}, 0.0, 1.0), 0.5);              // pure cubic
  EXPECT_EQ(first_crossing({1.0, 2, 0, 0}, 0.0, 1.0), 1.0);               // increasing: none
  // Tiny leading coefficient: essentially linear 0.5 - t.
  EXPECT_NEAR(first_crossing({0.5, -1, 1e-300, 1e-300}, 0.0, 1.0), 0.5, 1e-15);
  EXPECT_NEAR(first_crossing({0.5, -1, 0, 1e-17}, 0.0, 1.0), 0.5, 1e-15);
  // Level: p = 1 - t reaches 0.25 at 0.75.
  EXPECT_EQ(first_crossing({1.0, -1, 0, 0}, 0.25, 2.0), 0.75);
  // Root exactly at t_max, root beyond t_max.
  EXPECT_EQ(first_crossing({1.0, -1, 0, 0}, 0.0, 1.0), 1.0);
  EXPECT_TRUE(bracket_first_crossing({1.0, -1, 0, 0}, 0.0, 1.0).found);
  EXPECT_FALSE(bracket_first_crossing({1.0, -1, 0, 0}, 0.0, 0.9).found);
  // Precondition violated: p(0) <= level.
  EXPECT_EQ(first_crossing({0.0, 1, 0, 0}, 0.0, 1.0), 0.0);
}

TEST(Polynomial, TangentialTouches) {
  // (t - 0.25)^2 touches zero at 0.25. Near a double root the computed polynomial is already <= 0
  // within ~sqrt(eps) of it, and the crossing is reported there (conservatively early).
  EXPECT_NEAR(first_crossing({0.0625, -0.5, 1, 0}, 0.0, 1.0), 0.25, 1e-8);
  EXPECT_LE(first_crossing({0.0625, -0.5, 1, 0}, 0.0, 1.0), 0.25);
  // (t - 0.1)^2 (t + 2): double root not representable; conditioning ~ sqrt(eps).
  const Cubic c1 = from_roots(1.0, 0.1, 0.1, -2.0);
  EXPECT_NEAR(first_crossing(c1, 0.0, 1.0), 0.1, 1e-7);
  // Touch before a later simple root: (t - 0.3)^2 (0.8 - t).
  const Cubic c2 = from_roots(-1.0, 0.3, 0.3, 0.8);
  EXPECT_GT(c2[0], 0);
  EXPECT_NEAR(first_crossing(c2, 0.0, 1.0), 0.3, 1e-7);
  // A touch from above at a level: p = 1 - 4 t (1 - t) touches 0 at 0.5.
  EXPECT_NEAR(first_crossing({1.0, -4, 4, 0}, 0.0, 1.0), 0.5, 1e-8);
  // Triple root: -(t - 0.5)^3.
  EXPECT_NEAR(first_crossing(from_roots(-1.0, 0.5, 0.5, 0.5), 0.0, 1.0), 0.5, 1e-5);
  // Random double roots followed by anything: must stop at the double root.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  for (int i = 0; i < 1000; ++i) {
    const double r = u(rng), other = 1.0 + u(rng);
    const Cubic c = from_roots(-1.0, r, r, other);  // positive at 0, touches at r
    ASSERT_NEAR(first_crossing(c, 0.0, 1.0), r, 1e-6) << r;
  }
}

TEST(Polynomial, ScaleInvariance) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> root(-1.0, 2.0);
  for (int trial = 0; trial < 500; ++trial) {
    const double r1 = root(rng), r2 = root(rng), r3 = root(rng);
    Cubic c = from_roots(1.0, r1, r2, r3);
    if (c[0] < 0) c = scaled(c, -1);
    if (c[0] == 0) continue;
    const double base = first_crossing(c, 0.0, 1.0);
    for (double s : {1e-250, 1e-30, 1e30, 1e250})
      ASSERT_NEAR(first_crossing(scaled(c, s), 0.0, 1.0), base, 1e-9) << s;
  }
  // Mixed magnitudes: huge constant, tiny slope.
  EXPECT_NEAR(first_crossing({1e200, -1e200, 0, 0}, 0.0, 2.0), 1.0, 1e-15);
  EXPECT_NEAR(first_crossing({1e-200, -1e-190, 0, 0}, 0.0, 1.0), 1e-10, 1e-24);
}

TEST(Polynomial, RealRoots) {
  std::array<double, 3> r;
  ASSERT_EQ(real_roots(from_roots(2.0, -0.5, 0.25, 0.75), -1, 1, r), 3);
  EXPECT_NEAR(r[0], -0.5, 1e-15);
  EXPECT_NEAR(r[1], 0.25, 1e-15);
  EXPECT_NEAR(r[2], 0.75, 1e-15);
  ASSERT_EQ(real_roots(from_roots(2.0, -0.5, 0.25, 0.75), 0, 1, r), 2);
  EXPECT_NEAR(r[0], 0.25, 1e-15);
  // Double root reported once.
  ASSERT_EQ(real_roots({0.0625, -0.5, 1, 0}, 0, 1, r), 1);
  EXPECT_NEAR(r[0], 0.25, 1e-8);
  ASSERT_EQ(real_roots(from_roots(1.0, 0.1, 0.1, 0.6), 0, 1, r), 2);
  EXPECT_NEAR(r[0], 0.1, 1e-7);
  EXPECT_NEAR(r[1], 0.6, 1e-12);
  // No real roots: t^2 + 1; identically zero; constant.
  EXPECT_EQ(real_roots({1, 0, 1, 0}, -5, 5, r), 0);
  EXPECT_EQ(real_roots({0, 0, 0, 0}, -5, 5, r), 0);
  EXPECT_EQ(real_roots({3, 0, 0, 0}, -5, 5, r), 0);
  // Root at an interval end.
  ASSERT_EQ(real_roots({-1, 1, 0, 0}, 0, 1, r), 1);
  EXPECT_EQ(r[0], 1.0);
  // Random: roots vs known.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> root(-3.0, 3.0);
  for (int trial = 0; trial < 5000; ++trial) {
    double k[3] = {root(rng), root(rng), root(rng)};
    std::sort(k, k + 3);
    if (k[1] - k[0] < 1e-2 || k[2] - k[1] < 1e-2) continue;
    ASSERT_EQ(real_roots(from_roots(0.3, k[0], k[1], k[2]), -4, 4, r), 3);
    for (int i = 0; i < 3; ++i) ASSERT_NEAR(r[i], k[i], 1e-11);
  }
}
