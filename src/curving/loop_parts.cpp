#include "curving/loop_parts.h"

#include <algorithm>
#include <limits>
#include <string>

#include "curvemesh/core/geometry.h"
#include "curvemesh/core/parallel.h"

namespace curvemesh::detail {

// Smallest volume of `tets` (+inf when empty), without a per-tet array (a min does not depend on
// the order, so neither on the thread count).
double min_volume(const Points& x, const Tets& tets, int threads) {
  const double inf = std::numeric_limits<double>::infinity();
  return parallel_reduce(
      tets.rows(), threads, inf,
      [&](long long lo, long long hi) {
        double m = inf;
        for (long long t = lo; t < hi; ++t)
          m = std::min(m, tet_volume(x.row(tets(t, 0)), x.row(tets(t, 1)), x.row(tets(t, 2)), x.row(tets(t, 3))));
        return m;
      },
      [](double a, double b) { return std::min(a, b); }, 4096);
}

// The solver's per-sub-tet stiffness factors from per-element ones (per_element sub-tets each, in
// the band's element order, or the mesh's when the band is whole).
std::vector<double> sub_tet_factors(const std::vector<double>& element_factor, const std::vector<int>* band_ids,
                                    int per_element) {
  const size_t n = band_ids ? band_ids->size() : element_factor.size();
  std::vector<double> result(per_element * n);
  for (size_t i = 0; i < n; ++i)
    std::fill_n(result.begin() + per_element * i, per_element, element_factor[band_ids ? (*band_ids)[i] : i]);
  return result;
}

// Mesh ids of the band elements whose own θ (element_theta, band order) is below
// min(1, stiffen_window θ0): the one limiting the step and those about to.
std::vector<int> limiting_elements(const std::vector<double>& element_theta, const std::vector<int>* band_ids,
                                   double theta, const CurvingOptions& options) {
  const double below = std::min(1.0, options.stiffen_window * theta);
  std::vector<int> result;
  for (size_t i = 0; i < element_theta.size(); ++i)
    if (element_theta[i] < below) result.push_back(band_ids ? (*band_ids)[i] : static_cast<int>(i));
  return result;
}

// After a partial step θ0: multiplies the stiffness of limiting_elements (only `limiting` when
// element_theta is empty: criterion paper) by stiffen_factor, up to `cap`. Counts first-time
// stiffened elements in `stiffened`. Returns whether any factor changed.
bool stiffen_limiting_elements(const std::vector<double>& element_theta, const std::vector<int>* band_ids,
                               int limiting, double theta, const CurvingOptions& options, double cap,
                               std::vector<double>* element_stiffness, int* stiffened) {
  bool changed = false;
  auto stiffen = [&](int t) {
    double& f = (*element_stiffness)[t];
    if (f >= cap) return;
    *stiffened += f == 1.0;
    f = std::min(cap, f * options.stiffen_factor);
    changed = true;
  };
  if (element_theta.empty()) {
    if (limiting >= 0) stiffen(limiting);
    return changed;
  }
  for (int t : limiting_elements(element_theta, band_ids, theta, options)) stiffen(t);
  return changed;
}

double largest_share(const std::function<bool(double)>& fits) {
  double lo = 0, hi = 1;  // fits(lo), !fits(hi)
  for (int k = 1; k <= 32; ++k)
    if (!fits(k / 32.0)) {
      hi = k / 32.0;
      break;
    } else {
      lo = k / 32.0;
    }
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

StopReason stop_before_iteration(double gap, double tolerance, int iterations, const CurvingOptions& options,
                                 std::vector<double>* gaps) {
  if (gap <= tolerance) return StopReason::converged;
  if (iterations >= options.max_iterations) return StopReason::max_iterations;
  check_deadline(options.deadline, Stage::curving, "iteration " + std::to_string(iterations + 1));
  gaps->push_back(gap);
  const int window = options.slow_window;
  const size_t n = gaps->size();
  if (window > 0 && static_cast<int>(n) > window && gap > 0.5 * (*gaps)[n - 1 - window]) return StopReason::slow;
  return StopReason::none;
}

bool take_step(double theta, const Points& u, const std::vector<int>& moving, const Points& target, Points* x,
               Points* previous) {
  *x += theta * u;
  *previous = (1.0 - theta) * u;
  if (theta < 1.0) return false;
  for (int node : moving) x->row(node) = target.row(node);  // exactly on target
  return true;
}

void stiffen_after_partial_step(const std::vector<double>& element_theta, const std::vector<int>* band_ids,
                                int limiting, double theta, const CurvingOptions& options, int per_element,
                                std::vector<double>* element_stiffness, int* stiffened, ElasticitySolver* solver) {
  constexpr double kMaxStiffening = 1e6;
  if (options.stiffen_factor > 1 &&
      stiffen_limiting_elements(element_theta, band_ids, limiting, theta, options, kMaxStiffening, element_stiffness,
                                stiffened))
    solver->set_stiffness_factors(sub_tet_factors(*element_stiffness, band_ids, per_element));
}

}  // namespace curvemesh::detail
