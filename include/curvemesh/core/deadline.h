// A wall-clock deadline that long loops check cooperatively (--time-limit).
#pragma once

#include <chrono>
#include <string>

#include "curvemesh/core/error.h"

namespace curvemesh {

/// When the job must end; a default Deadline never expires. Plain data, cheap to copy into the
/// options of each stage.
struct Deadline {
  std::chrono::steady_clock::time_point at = std::chrono::steady_clock::time_point::max();
  double limit_seconds = 0;  // the limit it was made from, for messages (0: none)
};

/// A deadline `seconds` from now; seconds <= 0 gives none.
Deadline deadline_in(double seconds);

bool expired(const Deadline& deadline);

/// Seconds left (may be negative); a very large number without a deadline.
double remaining_seconds(const Deadline& deadline);

/// Throws Error(stage, 4 for cad/surface/volume or 5 for curving/quality) naming the stage and
/// `where` once the deadline has passed.
void check_deadline(const Deadline& deadline, Stage stage, const std::string& where);

/// The error check_deadline throws.
Error time_limit_error(const Deadline& deadline, Stage stage, const std::string& where);

}  // namespace curvemesh
