// Mesh-level quality report from a CertificationResult: counts, scaled Jacobian statistics and the
// paper's histogram. Plain data; the pipeline turns it into JSON.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "curvemesh/quality/certify.h"

namespace curvemesh {

/// Ordered (label, count) bins of the scaled Jacobian: "<=0", "(0,0.1]", "(0.1,0.2]", ..., "(0.9,1]".
using Histogram = std::vector<std::pair<std::string, long>>;

/// Bins `values` into the 11 bins above (values > 1 go to the last bin).
Histogram scaled_jacobian_histogram(const Eigen::VectorXd& values);

struct QualityReport {
  long certified_valid = 0;
  long certified_invalid = 0;
  long undecided = 0;
  double min_scaled_jacobian = 0;   // over all elements (1 for an empty mesh)
  double mean_scaled_jacobian = 0;  // arithmetic mean (1 for an empty mesh)
  Histogram histogram;              // of the per-element scaled Jacobian
  /// min over elements of min det J / det J_straight, det J_straight of the straight tet through
  /// the element's corners (1 if no element has a positive one). The curving moves interior
  /// vertices, so a valid curved element may have a flat or inverted straight tet: those are
  /// counted in straight_nonpositive and left out of the min.
  double min_det_ratio = 0;
  long straight_nonpositive = 0;
};

/// Per-element scaled Jacobians (see scaled_jacobian in certify.h), #T.
Eigen::VectorXd scaled_jacobians(const CertificationResult& result);

QualityReport quality_report(const CertificationResult& result);

/// One line, e.g. "12000 tets: 12000 valid, 0 invalid, 0 undecided; scaled Jacobian min 0.41 mean 0.97;
/// det ratio min 0.38".
std::string summary_line(const QualityReport& report);

}  // namespace curvemesh
