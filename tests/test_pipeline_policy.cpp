// The attempt policy (pipeline/attempt_policy.h), without CAD.
#include <gtest/gtest.h>

#include "curvemesh/pipeline/attempt_policy.h"

namespace cm = curvemesh;

namespace {

cm::AttemptOutcome outcome(int attempt, int off_cad, int refinable) {
  cm::AttemptOutcome o;
  o.attempt = attempt;
  o.nodes_off_cad = off_cad;
  o.refinable_corners = refinable;
  return o;
}

}  // namespace

TEST(AttemptPolicy, AnAttemptOnTheCadIsTaken) {
  const cm::AttemptThresholds thresholds;
  EXPECT_EQ(cm::decide(outcome(0, 0, 0), thresholds), cm::AttemptDecision::take);
  EXPECT_EQ(cm::decide(outcome(thresholds.max_attempts - 1, 0, 0), thresholds), cm::AttemptDecision::take);
}

TEST(AttemptPolicy, HeldBackNodesAreRefinedWhileAttemptsRemain) {
  cm::AttemptThresholds thresholds;
  thresholds.max_attempts = 3;
  EXPECT_EQ(cm::decide(outcome(0, 4, 2), thresholds), cm::AttemptDecision::refine_and_retry);
  EXPECT_EQ(cm::decide(outcome(1, 4, 2), thresholds), cm::AttemptDecision::refine_and_retry);
  EXPECT_EQ(cm::decide(outcome(2, 4, 2), thresholds), cm::AttemptDecision::take_best);
  thresholds.max_attempts = 1;  // --curvature-retries 0
  EXPECT_EQ(cm::decide(outcome(0, 4, 2), thresholds), cm::AttemptDecision::take_best);
}

TEST(AttemptPolicy, OnlyCuspCornersLeftIsNotRetried) {
  // Nodes off the CAD, but every corner of theirs is a CAD cusp: a finer surface folds there too.
  EXPECT_EQ(cm::decide(outcome(0, 3, 0), cm::AttemptThresholds{}), cm::AttemptDecision::take_best);
}

TEST(AttemptPolicy, FewerNodesOffTheCadWinThenTheEarlierAttempt) {
  EXPECT_TRUE(cm::better_attempt(outcome(1, 0, 0), outcome(0, 2, 1)));
  EXPECT_FALSE(cm::better_attempt(outcome(0, 2, 1), outcome(1, 0, 0)));
  EXPECT_TRUE(cm::better_attempt(outcome(0, 2, 1), outcome(1, 2, 5)));
  EXPECT_FALSE(cm::better_attempt(outcome(1, 2, 5), outcome(0, 2, 1)));
  EXPECT_FALSE(cm::better_attempt(outcome(0, 2, 1), outcome(0, 2, 1)));  // strict: an attempt is not better than itself
}
