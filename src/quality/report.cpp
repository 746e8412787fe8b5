#include "curvemesh/quality/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace curvemesh {

Histogram scaled_jacobian_histogram(const Eigen::VectorXd& values) {
  Histogram h;
  h.emplace_back("<=0", 0);
  for (int b = 0; b < 10; ++b) {
    char label[32];
    std::snprintf(label, sizeof label, "(%g,%g]", b / 10.0, (b + 1) / 10.0);
    h.emplace_back(label, 0);
  }
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    const double v = values(i);
    if (!(v > 0)) {
      ++h[0].second;
      continue;
    }
    // Bin b holds (b/10, (b+1)/10]; compare against the same decimal bounds the labels show.
    int b = static_cast<int>(std::ceil(v * 10)) - 1;
    b = std::clamp(b, 0, 9);
    if (b > 0 && v <= b / 10.0) --b;
    if (b < 9 && v > (b + 1) / 10.0) ++b;
    ++h[1 + b].second;
  }
  return h;
}

Eigen::VectorXd scaled_jacobians(const CertificationResult& result) {
  Eigen::VectorXd s(static_cast<Eigen::Index>(result.status.size()));
  for (Eigen::Index t = 0; t < s.size(); ++t) s(t) = scaled_jacobian(result, t);
  return s;
}

QualityReport quality_report(const CertificationResult& result) {
  QualityReport r;
  r.certified_valid = result.valid;
  r.certified_invalid = result.invalid;
  r.undecided = result.undecided;
  const Eigen::VectorXd s = scaled_jacobians(result);
  r.histogram = scaled_jacobian_histogram(s);
  if (s.size() == 0) {
    r.min_scaled_jacobian = r.mean_scaled_jacobian = r.min_det_ratio = 1;
    return r;
  }
  r.min_scaled_jacobian = s.minCoeff();
  r.mean_scaled_jacobian = s.mean();
  r.min_det_ratio = std::numeric_limits<double>::infinity();
  for (Eigen::Index t = 0; t < s.size(); ++t) {
    const double ratio = det_ratio(result, t);
    if (std::isfinite(ratio))
      r.min_det_ratio = std::min(r.min_det_ratio, ratio);
    else
      ++r.straight_nonpositive;
  }
  if (!std::isfinite(r.min_det_ratio)) r.min_det_ratio = 1;
  return r;
}

std::string summary_line(const QualityReport& r) {
  char line[256];
  std::snprintf(line, sizeof line,
                "%ld tets: %ld valid, %ld invalid, %ld undecided; scaled Jacobian min %.3g mean %.3g; det ratio min %.3g",
                r.certified_valid + r.certified_invalid + r.undecided, r.certified_valid, r.certified_invalid,
                r.undecided, r.min_scaled_jacobian, r.mean_scaled_jacobian, r.min_det_ratio);
  std::string out = line;
  if (r.straight_nonpositive > 0)
    out += " (" + std::to_string(r.straight_nonpositive) + " with a non-positive straight corner tet, left out)";
  return out;
}

}  // namespace curvemesh
