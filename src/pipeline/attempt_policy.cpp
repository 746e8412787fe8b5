#include "curvemesh/pipeline/attempt_policy.h"

namespace curvemesh {

bool better_attempt(const AttemptOutcome& a, const AttemptOutcome& b) {
  if (a.nodes_off_cad != b.nodes_off_cad) return a.nodes_off_cad < b.nodes_off_cad;
  return a.attempt < b.attempt;
}

const char* attempt_decision_name(AttemptDecision decision) {
  switch (decision) {
    case AttemptDecision::take: return "take";
    case AttemptDecision::refine_and_retry: return "refine_and_retry";
    case AttemptDecision::take_best: return "take_best";
  }
  return "unknown";
}

AttemptDecision decide(const AttemptOutcome& outcome, const AttemptThresholds& thresholds) {
  if (outcome.nodes_off_cad == 0) return AttemptDecision::take;
  if (outcome.attempt + 1 < thresholds.max_attempts && outcome.refinable_corners > 0)
    return AttemptDecision::refine_and_retry;
  return AttemptDecision::take_best;
}

}  // namespace curvemesh
