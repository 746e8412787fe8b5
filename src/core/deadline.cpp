#include "curvemesh/core/deadline.h"

#include <sstream>

namespace curvemesh {

Deadline deadline_in(double seconds) {
  Deadline d;
  if (!(seconds > 0)) return d;
  d.limit_seconds = seconds;
  d.at = std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds));
  return d;
}

bool expired(const Deadline& deadline) {
  return deadline.limit_seconds > 0 && std::chrono::steady_clock::now() >= deadline.at;
}

double remaining_seconds(const Deadline& deadline) {
  if (deadline.limit_seconds <= 0) return 1e30;
  return std::chrono::duration<double>(deadline.at - std::chrono::steady_clock::now()).count();
}

Error time_limit_error(const Deadline& deadline, Stage stage, const std::string& where) {
  const bool late_stage = stage == Stage::curving || stage == Stage::optimize || stage == Stage::quality;
  std::ostringstream os;
  os << "time limit of " << deadline.limit_seconds << " s reached in the " << stage_name(stage) << " stage ("
     << where << ")";
  return Error(stage, late_stage ? ExitCode::curving : ExitCode::meshing, os.str());
}

void check_deadline(const Deadline& deadline, Stage stage, const std::string& where) {
  if (expired(deadline)) throw time_limit_error(deadline, stage, where);
}

}  // namespace curvemesh
