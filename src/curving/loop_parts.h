// Parts of the curving loop shared by the P2 loop (curving.cpp) and the order-p one
// (curving_order_p.cpp). Private to the curving module.
#pragma once

#include <functional>
#include <vector>

#include "curvemesh/core/mesh.h"
#include "curvemesh/curving/band.h"
#include "curvemesh/curving/curving.h"
#include "curvemesh/curving/elasticity.h"
#include "curvemesh/curving/local_step.h"

namespace curvemesh::detail {

/// The elements the elasticity moves: their ids, sub-tets and control-net nodes, and the nodes it
/// holds fixed (the prescribed ones and those shared with elements outside the band).
template <typename Elements>
struct Band {
  int layers = 0;             // 0: whole mesh
  std::vector<int> elements;  // increasing tet ids
  Tets sub_tets;              // per_element per element, in the order of `elements` (empty when whole)
  Elements tet_nodes;         // one row per element (empty when whole)
  std::vector<char> fixed;    // #N
  bool whole = false;         // every element: the net's arrays are used instead
};

/// The band of `layers` element layers around the `moving` nodes (band.h); `sub_tets` holds
/// per_element rows per element of `tet_nodes`.
template <typename Elements>
Band<Elements> make_band(const Elements& tet_nodes, const Tets& sub_tets, int per_element,
                         const std::vector<char>& moving, const std::vector<char>& prescribed, int layers) {
  Band<Elements> b;
  const std::vector<char> in_band = band_elements(tet_nodes, static_cast<int>(moving.size()), moving, layers);
  for (size_t t = 0; t < in_band.size(); ++t)
    if (in_band[t]) b.elements.push_back(static_cast<int>(t));
  b.whole = b.elements.size() == in_band.size();
  b.layers = b.whole ? 0 : layers;
  if (b.whole) {
    b.fixed = prescribed;
    return b;
  }
  b.fixed = band_fixed_nodes(tet_nodes, in_band, prescribed);
  const Eigen::Index n = static_cast<Eigen::Index>(b.elements.size());
  b.sub_tets.resize(per_element * n, 4);
  b.tet_nodes.resize(n, tet_nodes.cols());
  for (Eigen::Index i = 0; i < n; ++i) {
    b.sub_tets.middleRows(per_element * i, per_element) =
        sub_tets.middleRows(per_element * static_cast<Eigen::Index>(b.elements[i]), per_element);
    b.tet_nodes.row(i) = tet_nodes.row(b.elements[i]);
  }
  return b;
}

/// Smallest volume of `tets` (+inf when empty); the same for any thread count.
double min_volume(const Points& x, const Tets& tets, int threads);

/// The solver's per-sub-tet stiffness factors from per-element ones (`per_element` sub-tets each,
/// in the band's element order, or the mesh's when band_ids is null).
std::vector<double> sub_tet_factors(const std::vector<double>& element_factor, const std::vector<int>* band_ids,
                                    int per_element);

/// Mesh ids of the band elements whose own θ (element_theta, band order) is below
/// min(1, stiffen_window θ0): the one limiting the step and those about to.
std::vector<int> limiting_elements(const std::vector<double>& element_theta, const std::vector<int>* band_ids,
                                   double theta, const CurvingOptions& options);

/// After a partial step θ0: multiplies the stiffness of limiting_elements (only `limiting` when
/// element_theta is empty: criterion paper) by stiffen_factor, up to `cap`. Counts first-time
/// stiffened elements in `stiffened`. Returns whether any factor changed.
bool stiffen_limiting_elements(const std::vector<double>& element_theta, const std::vector<int>* band_ids,
                               int limiting, double theta, const CurvingOptions& options, double cap,
                               std::vector<double>* element_stiffness, int* stiffened);

/// The local step search's options from the loop's (alpha, local_step_sweeps).
inline LocalStepOptions local_step_options(const CurvingOptions& options) {
  LocalStepOptions local;
  local.alpha = options.alpha;
  local.sweeps = options.local_step_sweeps;
  return local;
}

/// The share s in [0, 1] of a pull-back toward the straight shape: the first k/32 where `fits`
/// fails (fits(0) is assumed), refined by 40 bisections; the largest s found with fits(s).
double largest_share(const std::function<bool(double)>& fits);

/// Whether the loop stops before its next iteration, with boundary gap `gap`: converged (gap <=
/// tolerance), max_iterations (`iterations` done), slow (after the deadline check, `gap` appended
/// to `gaps`: it did not halve over the last options.slow_window iterations), else none.
StopReason stop_before_iteration(double gap, double tolerance, int iterations, const CurvingOptions& options,
                                 std::vector<double>* gaps);

/// x += θ u and the guess of the next solve (1 - θ) u; after a full step (θ >= 1) the `moving`
/// points are put exactly on their `target` rows and true is returned.
bool take_step(double theta, const Points& u, const std::vector<int>& moving, const Points& target, Points* x,
               Points* previous);

/// After a partial step, with options.stiffen_factor > 1: stiffen_limiting_elements (capped at 1e6)
/// and, when a factor changed, the solver's per-sub-tet factors (`per_element` sub-tets each).
void stiffen_after_partial_step(const std::vector<double>& element_theta, const std::vector<int>* band_ids,
                                int limiting, double theta, const CurvingOptions& options, int per_element,
                                std::vector<double>* element_stiffness, int* stiffened, ElasticitySolver* solver);

}  // namespace curvemesh::detail
