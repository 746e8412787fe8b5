// The attempt policy of the pipeline, in one place: when a curved mesh is taken, and when the
// surface is meshed again, refined where the curving could not put the boundary on the CAD.
//
// One attempt = surface mesh -> tets -> curving (the elastic loop, then the optimiser's repair of
// the boundary nodes the loop left short of the CAD; pipeline.cpp's curve_onto_cad). Its outcome is
// the boundary nodes still off the CAD afterwards. They sit at face corners where the curved
// boundary triangle folds (two CAD curves meeting at a small angle, a curve bulging across a thin
// face): a finer surface there removes the fold, unless the corner is a CAD cusp (two curves of
// the face meeting at < cusp_angle_deg at a CAD vertex), which folds at any size.
#pragma once

#include <optional>

namespace curvemesh {

/// What the policy knows about one attempt (no meshes: decide() is tested without CAD).
struct AttemptOutcome {
  int attempt = 0;            // 0-based
  int nodes_off_cad = 0;      // boundary nodes the curving (loop + repair) left off the CAD
  int refinable_corners = 0;  // face corners of their edges that are not CAD cusps
};

/// Every constant of the policy.
struct AttemptThresholds {
  int max_attempts = 3;             // 1 + PipelineOptions::curvature_retries
  double cusp_angle_deg = 5;        // CAD corners narrower than this fold at any size: not refined
  double refine_fraction = 0.5;     // a size point of this times the corner's shortest boundary edge
};

/// The one order of attempts: fewer nodes off the CAD, then the earlier attempt (coarser surface).
bool better_attempt(const AttemptOutcome& a, const AttemptOutcome& b);

enum class AttemptDecision {
  take,            // on the CAD: this attempt is the result
  refine_and_retry,  // mesh the surface again with size points at the refinable corners
  take_best,       // no retry left or nothing to refine: the best attempt so far is the result
};
const char* attempt_decision_name(AttemptDecision decision);

AttemptDecision decide(const AttemptOutcome& outcome, const AttemptThresholds& thresholds);

}  // namespace curvemesh
