// Classification, push planning and graph updates on synthetic observations.
#include <random>

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include "solver/decompose/decompose.h"
#include "solver/learn/classify.h"
#include "solver/learn/model_update.h"
#include "solver/learn/push_planner.h"
#include "solver/model/model_json.h"
#include "solver/motion/rigid_fit.h"

namespace hv::learn {
namespace {

constexpr double kSigma = 3e-5;  // one residual component, as measured on the emulated camera

// Marks of a 6 cm x 4 cm top centred at `c`.
motion::Points2 Marks(const Eigen::Vector2d& c) {
  return {c + Eigen::Vector2d(0.025, 0.015), c + Eigen::Vector2d(-0.025, 0.015),
          c + Eigen::Vector2d(-0.025, -0.015), c + Eigen::Vector2d(0.02, -0.015)};
}

PushObservation Observe(const model::Motion2& m, const Eigen::Vector2d& dir, std::mt19937_64* rng,
                        const Eigen::Vector2d& c = {0.1, 0.05}) {
  std::normal_distribution<double> n(0.0, kSigma / std::sqrt(2.0));
  PushObservation o;
  o.direction = dir.normalized();
  for (const auto& p : Marks(c)) {
    o.before.push_back(p + Eigen::Vector2d(n(*rng), n(*rng)));
    o.after.push_back(motion::Apply(m, p) + Eigen::Vector2d(n(*rng), n(*rng)));
    o.world_motion_m = std::max(o.world_motion_m, (motion::Apply(m, p) - p).norm());
  }
  return o;
}

model::Motion2 AboutPoint(double theta, const Eigen::Vector2d& c,
                          const Eigen::Vector2d& t = {0, 0}) {
  model::Motion2 m;
  m.theta = theta;
  m.t = c - Eigen::Rotation2Dd(theta) * c + t;
  return m;
}

ClassifyOptions Options() {
  ClassifyOptions o;
  o.sigma_m = kSigma;
  return o;
}

ChildShape Box(const Eigen::Vector2d& c = {0.1, 0.05}) { return {c, false}; }

// A push along +x stopped it: bounded, and a push towards its other side is next.
void ExpectBoundedWithTheOtherSideNext(const Verdict& v) {
  EXPECT_EQ(v.constraint.type, ConstraintType::kBounded);
  EXPECT_FALSE(v.settled);
  EXPECT_EQ(v.next, NextPush::kBoundedSide);
  EXPECT_LT(v.next_direction.x(), -0.99);
}

TEST(ClassifyTest, ATurnAndSlideIsFreeFromOnePush) {
  std::mt19937_64 rng(1);
  const auto v = ClassifyByModelSelection(
      {Observe(AboutPoint(0.15, {0.13, 0.07}, {0.03, 0.004}), {1, 0}, &rng)}, Box(), Options());
  EXPECT_EQ(v.constraint.type, ConstraintType::kFree);
  EXPECT_TRUE(v.settled);
  EXPECT_GT(v.constraint.confidence, 0.95);
  // A short slide is free too, but bounds just beyond it are not excluded.
  const auto short_slide = ClassifyByModelSelection(
      {Observe(AboutPoint(0.05, {0.13, 0.07}, {0.004, 0.0}), {1, 0}, &rng)}, Box(), Options());
  EXPECT_EQ(short_slide.constraint.type, ConstraintType::kFree);
  EXPECT_LT(short_slide.constraint.confidence, 0.9);
}

// How sure a free verdict is after one slide: bounds beyond the slide are not
// excluded, as likely as their share of the objects that slide (the prior,
// measured over the random scenes) times the share of stops beyond it.
TEST(ClassifyTest, AFreeSlideLeavesBoundsBeyondItAsLikelyAsTheirShare) {
  std::mt19937_64 rng(3);
  const ClassifyOptions o = Options();
  for (const double slid : {0.005, 0.015, 0.025, 0.035}) {
    const Eigen::Vector2d c(0.1, 0.05);
    const auto v = ClassifyByModelSelection(
        {Observe(AboutPoint(0.12, c, {slid, 0.0}), {1, 0}, &rng)}, Box(c), o);
    ASSERT_EQ(v.constraint.type, ConstraintType::kFree) << slid;
    const double beyond = o.bounded_prior * std::max(0.0, 1.0 - slid / o.bound_range_m);
    const double bounded = beyond / (beyond + 1.0 - o.bounded_prior);
    EXPECT_NEAR(v.constraint.confidence, 1.0 - bounded, 0.01) << slid;
  }
  // 15 mm, half way to the farthest bounds: about one in seven would be bounded.
  const auto mid = ClassifyByModelSelection(
      {Observe(AboutPoint(0.12, {0.1, 0.05}, {0.015, 0.0}), {1, 0}, &rng)}, Box(), o);
  EXPECT_LT(mid.constraint.confidence, 0.9);
  EXPECT_GT(mid.constraint.confidence, 0.8);
  // Left unchecked, it says why it is no surer.
  ClassifyOptions unchecked = o;
  unchecked.check_slide_bounded = 1;
  const auto left = ClassifyByModelSelection(
      {Observe(AboutPoint(0.12, {0.1, 0.05}, {0.015, 0.0}), {1, 0}, &rng)}, Box(), unchecked);
  EXPECT_TRUE(left.settled);
  ASSERT_TRUE(left.constraint.reason);
  EXPECT_NE(left.constraint.reason->find("without a stop: bounded at 1"), std::string::npos)
      << *left.constraint.reason;
}

// A child on a carrier is bounded more often than a floor object (the
// measured priors): the same 20 mm slide that leaves a floor object free at
// about 0.92 leaves a child bounded at about 16%, and it is checked.
TEST(ClassifyTest, AChildsSlideLeavesABoundLikelierThanAFloorObjectsSlide) {
  std::mt19937_64 rng(5);
  const ClassifyOptions o = Options();
  const Eigen::Vector2d c(0.1, 0.05);
  const PushObservation slide = Observe(AboutPoint(0.12, c, {0.02, 0.0}), {1, 0}, &rng);
  auto p_bounded = [&](double prior) {
    const double beyond = prior * (1.0 - 0.02 / o.bound_range_m);
    return beyond / (beyond + 1.0 - prior);
  };
  const auto on_floor = ClassifyByModelSelection({slide}, Box(c), o);
  EXPECT_EQ(on_floor.constraint.type, ConstraintType::kFree);
  EXPECT_TRUE(on_floor.settled);
  EXPECT_NEAR(on_floor.constraint.confidence, 1.0 - p_bounded(o.bounded_prior), 0.01);
  ChildShape child = Box(c);
  child.on_carrier = true;
  const auto on_carrier = ClassifyByModelSelection({slide}, child, o);
  EXPECT_EQ(on_carrier.constraint.type, ConstraintType::kFree);
  EXPECT_FALSE(on_carrier.settled);
  EXPECT_EQ(on_carrier.next, NextPush::kBoundedSide);
  EXPECT_NEAR(on_carrier.constraint.confidence, 1.0 - p_bounded(o.bounded_prior_on_carrier), 0.01);
  EXPECT_GT(p_bounded(o.bounded_prior_on_carrier), o.check_slide_bounded);
  EXPECT_LT(p_bounded(o.bounded_prior), o.check_slide_bounded);
}

// A slide so short that a bound stays likely (P(bounded) above
// check_slide_bounded) is checked once by a push back through the centroid:
// a stop there is a bound with both sides tried, a long slide is free.
TEST(ClassifyTest, AShortSlideIsCheckedByAPushBackThroughTheCentroid) {
  std::mt19937_64 rng(41);
  const ClassifyOptions o = Options();
  const Eigen::Vector2d c(0.1, 0.05);
  const PushObservation first = Observe(AboutPoint(0.12, c, {0.004, 0.0}), {1, 0}, &rng);
  const auto check = ClassifyByModelSelection({first}, Box(c), o);
  EXPECT_EQ(check.constraint.type, ConstraintType::kFree);
  EXPECT_FALSE(check.settled);
  EXPECT_EQ(check.next, NextPush::kBoundedSide);
  EXPECT_LT(check.next_direction.x(), -0.99);
  // Should the check not be made, the verdict stands with its doubt in it.
  EXPECT_TRUE(check.stands_unchecked);
  EXPECT_LT(check.constraint.confidence, 1.0 - o.check_slide_bounded);
  ASSERT_TRUE(check.constraint.reason);
  EXPECT_NE(check.constraint.reason->find("slid only 4.0 mm"), std::string::npos)
      << *check.constraint.reason;

  // Checked with the rule off, or after a slide long enough: settled at once.
  ClassifyOptions off = o;
  off.check_slide_bounded = 1;
  EXPECT_TRUE(ClassifyByModelSelection({first}, Box(c), off).settled);
  const auto far = ClassifyByModelSelection(
      {Observe(AboutPoint(0.12, c, {0.02, 0.0}), {1, 0}, &rng)}, Box(c), o);
  EXPECT_TRUE(far.settled);
  EXPECT_FALSE(far.stands_unchecked);

  // Back through the centroid (from where the first push left it) it stopped
  // 6 mm on: bounded, with both sides tried, so settled.
  const Eigen::Vector2d moved = c + Eigen::Vector2d(0.004, 0.0);
  auto back = [&](double slid_m, double end_speed) {
    model::Motion2 slide;
    slide.t = {-slid_m, 0};
    PushObservation p = Observe(slide, {-1, 0}, &rng, moved);
    p.through_centroid = true;
    p.end_speed_ratio = end_speed;
    p.finger_travel_m = 0.05;
    return p;
  };
  const auto bounded = ClassifyByModelSelection({first, back(0.010, 0.02)}, Box(moved), o);
  EXPECT_EQ(bounded.constraint.type, ConstraintType::kBounded);
  EXPECT_TRUE(bounded.settled);
  // Relative to where it stopped: the first push's end, 10 mm away, is its other limit.
  EXPECT_NEAR(bounded.constraint.limits_x.hi, 0.010, 0.001);
  EXPECT_NEAR(bounded.constraint.limits_x.lo, 0.0, 0.001);
  // It kept up with the finger 45 mm back: free, and sure of it.
  const auto free = ClassifyByModelSelection({first, back(0.045, 0.9)}, Box(moved), o);
  EXPECT_EQ(free.constraint.type, ConstraintType::kFree);
  EXPECT_TRUE(free.settled);
  EXPECT_GT(free.constraint.confidence, 0.95);
}

TEST(ClassifyTest, TurningAboutItsCentroidIsAnAxisWithItsCentre) {
  std::mt19937_64 rng(2);
  const Eigen::Vector2d c(0.1, 0.05);
  const auto v = ClassifyByModelSelection({Observe(AboutPoint(0.1, c), {0, 1}, &rng)},
                                          Box(c + Eigen::Vector2d(0.002, -0.001)), Options());
  EXPECT_EQ(v.constraint.type, ConstraintType::kAxis);
  EXPECT_TRUE(v.settled);
  EXPECT_LT((v.constraint.center - c).norm(), 5e-4);
}

TEST(ClassifyTest, SlidingWithoutTurningIsARailAlongItsMotion) {
  std::mt19937_64 rng(3);
  const Eigen::Vector2d rail = Eigen::Vector2d(std::sqrt(3.0) / 2, 0.5);
  model::Motion2 m;
  m.t = 0.012 * rail;
  const auto v = ClassifyByModelSelection({Observe(m, {1, 0}, &rng)}, Box(), Options());
  ASSERT_EQ(v.constraint.type, ConstraintType::kRail);
  EXPECT_TRUE(v.settled);
  EXPECT_LT(std::acos(std::min(1.0, std::abs(v.constraint.direction.dot(rail)))), 0.2 * M_PI / 180);
  ASSERT_TRUE(v.constraint.rail_limits);
  EXPECT_NEAR(v.constraint.rail_limits->hi - v.constraint.rail_limits->lo, 0.012, 1e-4);
}

TEST(ClassifyTest, AShortSlideAsksToSlideAlongTheRail) {
  std::mt19937_64 rng(4);
  model::Motion2 m;
  m.t = {0.0, -0.002};
  const auto v = ClassifyByModelSelection({Observe(m, {1, 0}, &rng)}, Box(), Options());
  EXPECT_FALSE(v.settled);
  EXPECT_EQ(v.next, NextPush::kAlongRail);
  EXPECT_GT(v.next_direction.y(), 0.99) << "back out of the end it may have slid into";
  auto along = [&](const model::Motion2& went, const Eigen::Vector2d& dir) {
    PushObservation p = Observe(went, dir, &rng);
    p.through_centroid = true;
    return p;
  };
  // Back along it, and still short: the next push goes the other way again.
  model::Motion2 back;
  back.t = {0.0, 0.0015};
  const auto once =
      ClassifyByModelSelection({Observe(m, {1, 0}, &rng), along(back, {0, 1})}, Box(), Options());
  EXPECT_FALSE(once.settled);
  EXPECT_EQ(once.next, NextPush::kAlongRail);
  EXPECT_LT(once.next_direction.y(), -0.99);
  // Short both ways along its line and across it (random-91: 0.1 mm each
  // way): no rail's ends lie that close; held, so fixed, at a set
  // confidence.
  const auto held = ClassifyByModelSelection(
      {Observe(m, {1, 0}, &rng), along(back, {0, 1}), along(m, {0, -1})}, Box(), Options());
  EXPECT_TRUE(held.settled);
  EXPECT_EQ(held.constraint.type, ConstraintType::kFixed);
  EXPECT_DOUBLE_EQ(held.constraint.confidence, Options().held_both_ways_confidence);
  EXPECT_NE(held.constraint.reason->find("both ways"), std::string::npos);
  // Slid along it twice the same way and still short: at a rail's end, or
  // held; no push would tell its direction.
  const auto stuck = ClassifyByModelSelection(
      {Observe(m, {1, 0}, &rng), along(m, {0, -1}), along(m, {0, -1})}, Box(), Options());
  EXPECT_FALSE(stuck.settled);
  EXPECT_EQ(stuck.next, NextPush::kNone);
  EXPECT_EQ(stuck.constraint.type, ConstraintType::kUnknown);
  EXPECT_NE(stuck.constraint.reason->find("not known"), std::string::npos);
}

TEST(ClassifyTest, ARailSeenByItsOutlineIsSlidBackAlongItToKnowItsDirection) {
  // random-8: a rail box covered by what it carries, followed by its outline
  // (0.4 mm per point), slid 11 mm to its rail's end; its direction was known
  // to about 2.9 degrees, and came out 2.9 off. It is slid back along the rail.
  std::mt19937_64 rng(8);
  const Eigen::Vector2d rail(0.5, std::sqrt(3.0) / 2);
  model::Motion2 there, back;
  there.t = 0.011 * rail;
  back.t = -0.03 * rail;
  auto outline = [](PushObservation p) {
    p.extra_sigma_m = 4e-4;
    p.outline_tracked = true;
    return p;
  };
  const PushObservation first = outline(Observe(there, {0.34, 0.94}, &rng));
  const auto v = ClassifyByModelSelection({first}, Box(), Options());
  EXPECT_FALSE(v.settled);
  EXPECT_EQ(v.next, NextPush::kAlongRail);
  EXPECT_LT(v.next_direction.dot(rail), -0.99) << "back the way it came";
  PushObservation second = outline(Observe(back, -rail, &rng));
  second.through_centroid = true;
  const auto w = ClassifyByModelSelection({first, second}, Box(), Options());
  EXPECT_TRUE(w.settled);
  ASSERT_EQ(w.constraint.type, ConstraintType::kRail);
  EXPECT_LT(std::acos(std::min(1.0, std::abs(w.constraint.direction.dot(rail)))), 0.5 * M_PI / 180);
  // Seen by its marks, the same slide settles it at once.
  EXPECT_TRUE(
      ClassifyByModelSelection({Observe(there, {0.34, 0.94}, &rng)}, Box(), Options()).settled);
}

TEST(ClassifyTest, StillnessIsFixedAfterTwoDirectionsOrOneHeldAtTheForceLimitWithAMoment) {
  std::mt19937_64 rng(5);
  const auto one = ClassifyByModelSelection({Observe({}, {1, 0}, &rng)}, Box(), Options());
  EXPECT_FALSE(one.settled);
  EXPECT_EQ(one.constraint.type, ConstraintType::kUnknown);
  EXPECT_EQ(one.next, NextPush::kOtherDirection);
  EXPECT_NE(one.constraint.reason->find("rail across"), std::string::npos);
  // Held at the force limit with a 20 mm arm: only a rail across the push
  // stays so, and the verdict says so, at no more than still_once_confidence.
  std::mt19937_64 rng_once(55);
  PushObservation held = Observe({}, {1, 0}, &rng_once);
  held.blocked = true;
  held.moment_arm_m = 0.02;
  const auto once = ClassifyByModelSelection({held}, Box(), Options());
  EXPECT_TRUE(once.settled);
  EXPECT_EQ(once.constraint.type, ConstraintType::kFixed);
  EXPECT_LE(once.constraint.confidence, Options().still_once_confidence);
  EXPECT_GT(once.constraint.confidence, 0.5);
  ASSERT_TRUE(once.constraint.reason);
  EXPECT_NE(once.constraint.reason->find("unless a rail across"), std::string::npos);
  // Round (or maybe round), held so: fixed too, but at a guess's confidence,
  // since an axis the finger could not turn stays as still.
  const auto round_once = ClassifyByModelSelection({held}, {{0.1, 0.05}, true}, Options());
  EXPECT_TRUE(round_once.settled);
  EXPECT_EQ(round_once.constraint.type, ConstraintType::kFixed);
  EXPECT_LE(round_once.constraint.confidence, Options().round_fixed_confidence);
  ASSERT_TRUE(round_once.constraint.reason);
  EXPECT_NE(round_once.constraint.reason->find("unless a rail across"), std::string::npos);
  EXPECT_NE(round_once.constraint.reason->find("round and never turned"), std::string::npos);
  // Not so: without a moment (an axis through the contact line would stay
  // too), short of the force limit, with its top hidden (random-8: a covered
  // carrier held so was a rail), with the option off, or by the paper's
  // rule.
  auto expect_another_direction = [&](const PushObservation& p, const ChildShape& shape,
                                      const ClassifyOptions& o, bool paper, const char* why) {
    const auto v = paper ? ClassifyPaper({p}, shape, o) : ClassifyByModelSelection({p}, shape, o);
    EXPECT_FALSE(v.settled) << why;
    EXPECT_EQ(v.next, NextPush::kOtherDirection) << why;
  };
  PushObservation no_arm = held;
  no_arm.moment_arm_m = 0.002;
  expect_another_direction(no_arm, Box(), Options(), false, "no moment");
  PushObservation not_blocked = held;
  not_blocked.blocked = false;
  expect_another_direction(not_blocked, Box(), Options(), false, "short of the force limit");
  ChildShape covered = Box();
  covered.top_seen = false;
  expect_another_direction(held, covered, Options(), false, "top hidden");
  // With more marks than one object carries: two flush objects merged, held
  // where the finger met the fixed one (random-576).
  ChildShape two_marked = Box();
  two_marked.may_be_two = true;
  expect_another_direction(held, two_marked, Options(), false, "may be two objects");
  EXPECT_NE(ClassifyByModelSelection({held}, two_marked, Options())
                .constraint.reason->find("it may be two"),
            std::string::npos);
  ClassifyOptions off = Options();
  off.still_once_confidence = 0;
  expect_another_direction(held, Box(), off, false, "option off");
  expect_another_direction(held, Box(), Options(), true, "the paper's rule");
  const auto two = ClassifyByModelSelection(
      {Observe({}, {1, 0}, &rng), Observe({}, {0.2, 1}, &rng)}, Box(), Options());
  EXPECT_TRUE(two.settled);
  EXPECT_EQ(two.constraint.type, ConstraintType::kFixed);
  EXPECT_GT(two.constraint.confidence, 0.9);
  // Still under two pushes, but maybe an axis the finger never turned: fixed
  // at most 0.5, with the reason.
  auto expect_fixed_only_maybe = [&](const ChildShape& shape, const char* why) {
    const auto v = ClassifyByModelSelection({Observe({}, {1, 0}, &rng), Observe({}, {0, 1}, &rng)},
                                            shape, Options());
    EXPECT_EQ(v.constraint.type, ConstraintType::kFixed) << why;
    EXPECT_LE(v.constraint.confidence, 0.5) << why;
    ASSERT_TRUE(v.constraint.reason) << why;
    EXPECT_NE(v.constraint.reason->find(why), std::string::npos) << *v.constraint.reason;
  };
  // A round object: only friction turns an axis.
  expect_fixed_only_maybe({{0.1, 0.05}, true}, "round and never turned");
  // A body whose top was hidden: its footprint is the carving's guess
  // (random-7 at 3x noise: a covered axis cylinder looked square, fixed at 0.98).
  learn::ChildShape hidden = Box();
  hidden.top_seen = false;
  expect_fixed_only_maybe(hidden, "hidden");
  // One nearly round, which the carving may have squared (random-25 under a
  // finger with no grip: a pinned cylinder whose hull filled 86% of its
  // rectangle, fixed at 0.99).
  learn::ChildShape nearly = Box();
  nearly.may_be_round = true;
  expect_fixed_only_maybe(nearly, "nearly round");
}

TEST(ClassifyTest, ABoundsReachEndsOnTheBoxOfBoundsAboutWhereTheScanSawIt) {
  // Property: from any offset inside the box, a slide of BoundReach along any
  // direction ends on its edge, and every point short of that is inside it.
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double range = 0.025;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector2d offset(range * u(rng), range * u(rng));
    const Eigen::Vector2d dir = Eigen::Vector2d(u(rng), u(rng)).normalized();
    const double reach = BoundReach(offset, dir, range);
    ASSERT_GE(reach, 0.0);
    const Eigen::Vector2d end = offset + reach * dir;
    EXPECT_NEAR(end.cwiseAbs().maxCoeff(), range, 1e-12) << "trial " << trial;
    for (double f : {0.0, 0.25, 0.5, 0.9})
      EXPECT_LE((offset + f * reach * dir).cwiseAbs().maxCoeff(), range + 1e-12);
  }
  // Along an axis it is the room to that side; past the edge, none.
  EXPECT_NEAR(BoundReach({0.008, 0.0}, {-1, 0}, range), 0.033, 1e-12);
  EXPECT_NEAR(BoundReach({0.008, 0.0}, {1, 0}, range), 0.017, 1e-12);
  EXPECT_EQ(BoundReach({0.03, 0.0}, {1, 0}, range), 0.0);
}

TEST(ClassifyTest, ACheckPushKnowsWhereTheBodyStandsFromWhereTheScanSawIt) {
  // The explorer weighs a check back against one the same way by it.
  std::mt19937_64 rng(6);
  PushObservation turned = Observe(AboutPoint(0.3, {0.12, 0.06}, {0.01, 0}), {1, 0}, &rng);
  turned.end_speed_ratio = 0.15;
  const auto doubt = ClassifyByModelSelection({turned}, Box(), Options());
  ASSERT_EQ(doubt.next, NextPush::kBoundedSide);
  ASSERT_TRUE(doubt.check_offset);
  // The shape's centroid is where it is now; the push brought it there.
  const Eigen::Vector2d now(0.1, 0.05);
  const Eigen::Vector2d went =
      now - motion::Apply(motion::Inverse(AboutPoint(0.3, {0.12, 0.06}, {0.01, 0})), now);
  EXPECT_NEAR((*doubt.check_offset - went).norm(), 0.0, 2e-4);
}

TEST(ClassifyTest, AStallWithAMomentIsCheckedThroughTheCentroidBeforeItCountsAsABound) {
  // Pushed off its centroid, a free object turns away and the finger slides
  // along its side: the end is slow, bounded or not.
  std::mt19937_64 rng(6);
  PushObservation turned = Observe(AboutPoint(0.3, {0.12, 0.06}, {0.01, 0}), {1, 0}, &rng);
  turned.end_speed_ratio = 0.15;
  const auto doubt = ClassifyByModelSelection({turned}, Box(), Options());
  EXPECT_EQ(doubt.constraint.type, ConstraintType::kFree);
  EXPECT_FALSE(doubt.settled);
  EXPECT_EQ(doubt.next, NextPush::kBoundedSide);
  EXPECT_LT(doubt.next_direction.x(), -0.99);  // back the other way, through the centroid

  // Through the centroid it stalls again: a bound, and the other side is next.
  model::Motion2 nudge;
  nudge.t = {0.002, 0};
  PushObservation stalled = Observe(nudge, {1, 0}, &rng);
  stalled.through_centroid = true;
  stalled.end_speed_ratio = 0.05;
  const auto bounded = ClassifyByModelSelection({turned, stalled}, Box(), Options());
  EXPECT_EQ(bounded.constraint.type, ConstraintType::kBounded);
  EXPECT_FALSE(bounded.settled);
  EXPECT_LT(bounded.next_direction.x(), -0.99);

  // Through the centroid it keeps up with the finger: free after all.
  model::Motion2 slide;
  slide.t = {0.03, 0};
  PushObservation went_on = Observe(slide, {1, 0}, &rng);
  went_on.through_centroid = true;
  went_on.end_speed_ratio = 0.9;
  const auto free = ClassifyByModelSelection({turned, went_on}, Box(), Options());
  EXPECT_EQ(free.constraint.type, ConstraintType::kFree);
  EXPECT_TRUE(free.settled);
}

TEST(ClassifyTest, ASlowdownThatTurnedAwayAsAFreeBodyDoesNeedsNoCheckPush) {
  // A free body keeps s = c^2 / (a^2 + c^2) of the finger's speed at its
  // centroid and turns by w = a / (a^2 + c^2) per metre of finger: at 20%
  // speed with a friction radius c of 20 mm, w = sqrt(s (1 - s)) / c = 20
  // rad/m. Turning 5 times slower than that, it slid on, as free objects do
  // where the finger slides along an oblique face; a held centroid turns
  // faster.
  constexpr double kC = 0.02, kS = 0.2;
  const double free_turn = std::sqrt(kS * (1 - kS)) / kC;
  std::mt19937_64 rng(23);
  ChildShape shape = Box();
  shape.friction_radius_m = kC;
  PushObservation slow = Observe(AboutPoint(0.3, {0.12, 0.06}, {0.03, 0}), {1, 0}, &rng);
  slow.end_speed_ratio = kS;
  slow.end_turn_per_m = free_turn / 5;
  const auto slid = ClassifyByModelSelection({slow}, shape, Options());
  EXPECT_EQ(slid.constraint.type, ConstraintType::kFree);
  EXPECT_TRUE(slid.settled);
  EXPECT_GT(slid.constraint.confidence, 0.9);
  EXPECT_NE(slid.constraint.reason->find("turning away as a free body does"), std::string::npos);

  // Turning as fast as a free body would: a bound or a turn, so checked
  // through the centroid.
  PushObservation turned = slow;
  turned.end_turn_per_m = free_turn;
  const auto doubt = ClassifyByModelSelection({turned}, shape, Options());
  EXPECT_FALSE(doubt.settled);
  EXPECT_EQ(doubt.next, NextPush::kBoundedSide);
  EXPECT_LT(doubt.next_direction.x(), -0.99);
  // So is one that barely turned, a covered one, one followed by its
  // outline, one without a friction radius, and any with the rule off.
  PushObservation still = slow;
  still.end_turn_per_m = 1.0;
  EXPECT_FALSE(ClassifyByModelSelection({still}, shape, Options()).settled);
  // Only the finger's friction turns a disk: a free one also keeps the speed
  // its contact normal allows (here cos 0.3, so 0.3), a held one does not.
  ChildShape round = shape;
  round.round = true;
  EXPECT_FALSE(ClassifyByModelSelection({slow}, round, Options()).settled) << "normal unknown";
  PushObservation sliding_off = slow;
  sliding_off.end_contact_cos = 0.3;
  EXPECT_TRUE(ClassifyByModelSelection({sliding_off}, round, Options()).settled);
  PushObservation held = slow;
  held.end_contact_cos = 0.9;  // the finger pushed at its centre, yet it slowed to 20%
  EXPECT_FALSE(ClassifyByModelSelection({held}, round, Options()).settled);
  ChildShape covered = shape;
  covered.top_seen = false;
  EXPECT_FALSE(ClassifyByModelSelection({slow}, covered, Options()).settled);
  PushObservation outline = slow;
  outline.outline_tracked = true;
  EXPECT_FALSE(ClassifyByModelSelection({outline}, shape, Options()).settled);
  EXPECT_FALSE(ClassifyByModelSelection({slow}, Box(), Options()).settled);
  ClassifyOptions off = Options();
  off.free_turn_radius_ratio = 0;
  EXPECT_FALSE(ClassifyByModelSelection({slow}, shape, off).settled);
  off.free_turn_radius_ratio = -1;
  EXPECT_NE(ClassifyByModelSelection({slow}, shape, off)
                .constraint.reason->find("free_turn_radius_ratio"),
            std::string::npos);
  off = Options();
  off.min_end_turn_per_m = 0;
  EXPECT_NE(
      ClassifyByModelSelection({slow}, shape, off).constraint.reason->find("min_end_turn_per_m"),
      std::string::npos);
  off = Options();
  off.round_follow_ratio = 1.5;
  EXPECT_NE(
      ClassifyByModelSelection({slow}, shape, off).constraint.reason->find("round_follow_ratio"),
      std::string::npos);
}

TEST(ClassifyTest, ATurnAboutAHeldCentroidIsABoundWithoutACheckPush) {
  // At 10% of the finger's speed a free body with a friction radius of 20 mm
  // turns by at most sqrt(0.1 * 0.9) / 0.02 = 15 rad/m; at 30 rad/m it turned
  // about a centroid that something held.
  std::mt19937_64 rng(29);
  ChildShape shape = Box();
  shape.friction_radius_m = 0.02;
  PushObservation held = Observe(AboutPoint(0.3, {0.12, 0.06}, {0.01, 0}), {1, 0}, &rng);
  held.end_speed_ratio = 0.1;
  held.end_turn_per_m = 30;
  const auto v = ClassifyByModelSelection({held}, shape, Options());
  ExpectBoundedWithTheOtherSideNext(v);
  // Turning as a free body may, or with the rule off: checked through the centroid.
  PushObservation turned = held;
  turned.end_turn_per_m = 15;
  ClassifyOptions off = Options();
  off.held_turn_radius_ratio = 0;
  for (const auto& [p, o] : {std::pair{turned, Options()}, std::pair{held, off}}) {
    const auto doubt = ClassifyByModelSelection({p}, shape, o);
    EXPECT_EQ(doubt.constraint.type, ConstraintType::kFree);
    EXPECT_LT(doubt.next_direction.x(), -0.99);
  }
  off.held_turn_radius_ratio = 1;
  EXPECT_NE(ClassifyByModelSelection({held}, shape, off)
                .constraint.reason->find("held_turn_radius_ratio"),
            std::string::npos);
}

TEST(ClassifyTest, ACentroidThatWentOffToTheSideOfThePushMetABound) {
  // A free body's centroid goes the way the finger's force points, within
  // 90 degrees less the finger's friction angle of the push; at 115 degrees
  // it was held along the push and slid along a bound on the other axis.
  std::mt19937_64 rng(31);
  PushObservation aside = Observe(AboutPoint(0.3, {0.12, 0.06}, {0.01, 0}), {1, 0}, &rng);
  aside.end_speed_ratio = 0.4;  // not slow: no other rule sees it
  aside.end_heading_rad = 2.0;
  const auto v = ClassifyByModelSelection({aside}, Box(), Options());
  ExpectBoundedWithTheOtherSideNext(v);
  ASSERT_TRUE(v.constraint.reason);
  EXPECT_NE(v.constraint.reason->find("went off at 115 degrees"), std::string::npos);
  // Within the cone, through the centroid, followed by its outline, or with
  // the rule off: free.
  PushObservation ahead = aside, through = aside, outline = aside;
  ahead.end_heading_rad = 1.0;
  through.through_centroid = true;
  outline.outline_tracked = true;
  // (A 10 mm slide may lie short of a bound: that check is off here.)
  ClassifyOptions unchecked = Options();
  unchecked.check_slide_bounded = 1;
  ClassifyOptions off = unchecked;
  off.free_heading_max_rad = M_PI;
  for (const auto& [p, o] : {std::pair{ahead, unchecked}, std::pair{through, unchecked},
                             std::pair{outline, unchecked}, std::pair{aside, off}}) {
    const auto free = ClassifyByModelSelection({p}, Box(), o);
    EXPECT_EQ(free.constraint.type, ConstraintType::kFree);
    EXPECT_TRUE(free.settled);
  }
  off.free_heading_max_rad = 0;
  EXPECT_NE(
      ClassifyByModelSelection({aside}, Box(), off).constraint.reason->find("free_heading_max_rad"),
      std::string::npos);
}

TEST(ClassifyTest, ACentroidThatWentOffAtUnder90DegreesIsABoundOnlyLikely) {
  // The 75 degrees rest on the finger's grip: one with none pushes along the
  // face normal, up to 90 degrees off its way (random-90 at 3x under a finger
  // with no grip: a free box went off at 78 degrees, called bounded at 1.00).
  std::mt19937_64 rng(32);
  PushObservation aside = Observe(AboutPoint(0.3, {0.12, 0.06}, {0.01, 0}), {1, 0}, &rng);
  aside.end_speed_ratio = 0.4;
  aside.end_heading_rad = 78 * M_PI / 180;
  const auto v = ClassifyByModelSelection({aside}, Box(), Options());
  ExpectBoundedWithTheOtherSideNext(v);
  EXPECT_NEAR(v.constraint.confidence, Options().aside_stop_confidence, 1e-9);
  ASSERT_TRUE(v.constraint.reason);
  EXPECT_NE(v.constraint.reason->find("no grip"), std::string::npos) << *v.constraint.reason;
  // Beyond 90 degrees no finger's force points: as sure as the fit. So is
  // one whose other side the force limit stopped too.
  PushObservation beyond = aside;
  beyond.end_heading_rad = 100 * M_PI / 180;
  model::Motion2 back;
  back.t = {-0.004, 0};
  PushObservation blocked = Observe(back, {-1, 0}, &rng);
  blocked.blocked = true;
  EXPECT_GT(ClassifyByModelSelection({beyond}, Box(), Options()).constraint.confidence, 0.99);
  EXPECT_GT(ClassifyByModelSelection({aside, blocked}, Box(), Options()).constraint.confidence,
            0.99);
  ClassifyOptions bad = Options();
  bad.aside_stop_confidence = 1.5;
  EXPECT_NE(ClassifyByModelSelection({aside}, Box(), bad)
                .constraint.reason->find("aside_stop_confidence"),
            std::string::npos);
}

TEST(ClassifyTest, APushTheFingerPassedByDoesNotTellARoundRail) {
  // random-26 under a finger with no grip: pushed across, the finger slid
  // round a free cylinder (it moved 0.1 mm); pushed through its centroid, it
  // slid straight along the push, as a rail or a free disk does. Only a push
  // that slid it or that it stood against tells them apart.
  std::mt19937_64 rng(33);
  model::Motion2 nudge, slide;
  nudge.t = {0, 0.0001};  // along the rail, so a rail explains it
  slide.t = {0, 0.03};
  ChildShape disk = Box();
  disk.round = true;
  PushObservation passed = Observe(nudge, {1, 0}, &rng);
  passed.finger_travel_m = 0.01;
  PushObservation along = Observe(slide, {0, 1}, &rng);
  along.through_centroid = true;
  const auto v = ClassifyByModelSelection({passed, along}, disk, Options());
  EXPECT_FALSE(v.settled);
  EXPECT_EQ(v.constraint.type, ConstraintType::kUnknown);
  EXPECT_EQ(v.next, NextPush::kOtherDirection);
  ASSERT_TRUE(v.constraint.reason);
  EXPECT_NE(v.constraint.reason->find("round free object"), std::string::npos);
  // Stopped by the force limit across it: a rail.
  PushObservation stood = passed;
  stood.blocked = true;
  const auto rail = ClassifyByModelSelection({stood, along}, disk, Options());
  EXPECT_TRUE(rail.settled);
  EXPECT_EQ(rail.constraint.type, ConstraintType::kRail);
}

TEST(ClassifyTest, APushWithAMomentThatAllButStoppedMetABound) {
  // A free object turning under the finger keeps a few tenths of its speed;
  // one whose centroid nearly stopped was held.
  std::mt19937_64 rng(17);
  PushObservation held = Observe(AboutPoint(0.3, {0.12, 0.06}, {0.01, 0}), {1, 0}, &rng);
  held.end_speed_ratio = 0.02;
  const auto v = ClassifyByModelSelection({held}, Box(), Options());
  ExpectBoundedWithTheOtherSideNext(v);
  // Followed by its outline, the end speed is the contact's, not the
  // centroid's: no such conclusion.
  held.outline_tracked = true;
  EXPECT_EQ(ClassifyByModelSelection({held}, Box(), Options()).constraint.type,
            ConstraintType::kFree);
  // Off, it is checked through the centroid as any slowdown is.
  ClassifyOptions no_stall = Options();
  no_stall.stall_ratio = 0;
  held.outline_tracked = false;
  const auto doubt = ClassifyByModelSelection({held}, Box(), no_stall);
  EXPECT_EQ(doubt.constraint.type, ConstraintType::kFree);
  EXPECT_LT(doubt.next_direction.x(), -0.99);
  no_stall.stall_ratio = 0.5;  // above doubtful_ratio
  EXPECT_NE(
      ClassifyByModelSelection({held}, Box(), no_stall).constraint.reason->find("stall_ratio"),
      std::string::npos);
}

TEST(ClassifyTest, AStallThatASlideBeyondAnyBoundsRangeFollowedWasTheFingerLosingIt) {
  // random-44 at 3x: a free child stalled at 3% of the finger's speed under
  // a push with a moment (the finger slid off it as it turned away), then
  // slid 45 mm back through its centroid. No bound allows that.
  std::mt19937_64 rng(23);
  const model::Motion2 turn = AboutPoint(0.3, {0.12, 0.06}, {0.01, 0});
  PushObservation held = Observe(turn, {1, 0}, &rng);
  held.end_speed_ratio = 0.03;
  const Eigen::Vector2d after_stall = motion::Apply(turn, Eigen::Vector2d(0.1, 0.05));
  auto back = [&](double slide) {
    model::Motion2 m;
    m.t = {-slide, 0};
    PushObservation p = Observe(m, {-1, 0}, &rng, after_stall);
    p.through_centroid = true;
    p.finger_travel_m = 0.05;
    return ClassifyByModelSelection({held, p}, Box(after_stall - Eigen::Vector2d(slide, 0)),
                                    Options());
  };
  const auto far = back(0.045);
  EXPECT_TRUE(far.settled);
  EXPECT_EQ(far.constraint.type, ConstraintType::kFree);
  EXPECT_GT(far.constraint.confidence, 0.9);
  // Back by less than a bound's range (25 mm), the stall still stands.
  EXPECT_EQ(back(0.012).constraint.type, ConstraintType::kBounded);
  // So it does when the force limit stopped the first push.
  held.blocked = true;
  EXPECT_EQ(back(0.045).constraint.type, ConstraintType::kBounded);
}

// A bound is a box on the axes around where the scan saw the body, at most
// `bound_range_m` out along each: a stop farther out along one was something
// else's (random-177: a free box, blocked 28 mm out along y against a
// neighbour the scan had merged with it, was bounded at 1.00).
TEST(ClassifyTest, AStopFartherOutAlongAnAxisThanAnyBoundIsNoBoundOfItsOwn) {
  std::mt19937_64 rng(7);
  const ClassifyOptions o = Options();
  const Eigen::Vector2d c(0.1, 0.05);
  auto blocked_after = [&](const Eigen::Vector2d& slide) {
    PushObservation p = Observe(AboutPoint(0.1, c, slide), slide, &rng, c);
    p.through_centroid = true;
    p.blocked = true;
    p.end_speed_ratio = 0;
    p.finger_travel_m = slide.norm();
    return p;
  };
  // 20 mm out along both (28 mm away): a corner of bounds that reach 20 mm.
  const Eigen::Vector2d diagonal(0.02, 0.02), along_x(0.03, 0.0);
  const auto corner = ClassifyByModelSelection({blocked_after(diagonal)}, Box(c + diagonal), o);
  EXPECT_EQ(corner.constraint.type, ConstraintType::kBounded);
  // 30 mm out along x: beyond every bound, so free, and no surer than that.
  const auto beyond = ClassifyByModelSelection({blocked_after(along_x)}, Box(c + along_x), o);
  EXPECT_EQ(beyond.constraint.type, ConstraintType::kFree);
  EXPECT_TRUE(beyond.settled);
  EXPECT_LE(beyond.constraint.confidence, o.beyond_bounds_confidence);
  EXPECT_GT(beyond.constraint.confidence, 0.5);
  ASSERT_TRUE(beyond.constraint.reason);
  EXPECT_NE(beyond.constraint.reason->find("stopped 30.0 mm along an axis"), std::string::npos)
      << *beyond.constraint.reason;
  // Only where marks placed it: an outline's place is too coarse to say so.
  PushObservation outlined = blocked_after(along_x);
  outlined.outline_tracked = true;
  EXPECT_EQ(ClassifyByModelSelection({outlined}, Box(c + along_x), o).constraint.type,
            ConstraintType::kBounded);
}

// Held within a few millimetres both ways: bounded, but a body jammed
// against a neighbour, or an axis that gave a little, stops as soon
// (random-150: an axis box flush against a free one, bounded at 0.95).
TEST(ClassifyTest, AStopThatATurnAboutOnePointExplainsIsAnAxisNotABound) {
  // Pushed with a moment, it turned about a point 6 mm from where the scan
  // put its centroid (a coarse outline's place), its centroid slowing to 8%
  // of the finger's speed; back through the centroid it did not move at the
  // force limit.
  // A turn about that point explains both pushes about as well as a free
  // motion with bounds: the pivot held it (random-698).
  std::mt19937_64 rng(31);
  const Eigen::Vector2d c(0.1, 0.05);
  const Eigen::Vector2d pivot = c + Eigen::Vector2d(0.005, -0.004);
  PushObservation turned = Observe(AboutPoint(0.6, pivot), {1, 0}, &rng, c);
  turned.end_speed_ratio = 0.08;
  turned.finger_travel_m = 0.04;
  const ChildShape shape = Box(c);
  const auto doubt = ClassifyByModelSelection({turned}, shape, Options());
  ASSERT_EQ(doubt.constraint.type, ConstraintType::kFree);  // the pivot is off the centroid
  ASSERT_EQ(doubt.next, NextPush::kBoundedSide);
  const model::Motion2 turn = AboutPoint(0.6, pivot);
  PushObservation held = Observe(model::Motion2{}, {-1, 0}, &rng, motion::Apply(turn, c));
  held.through_centroid = true;
  held.blocked = true;
  held.end_speed_ratio = 0;
  held.finger_travel_m = 0.001;
  const auto v = ClassifyByModelSelection({turned, held}, shape, Options());
  EXPECT_EQ(v.constraint.type, ConstraintType::kAxis);
  EXPECT_TRUE(v.settled);
  EXPECT_LE(v.constraint.confidence, Options().axis_over_bounded_confidence);
  EXPECT_LT((v.constraint.center - pivot).norm(), 1e-3);
  ASSERT_TRUE(v.constraint.reason);
  EXPECT_NE(v.constraint.reason->find("held on an axis rather than bounded"), std::string::npos)
      << *v.constraint.reason;
  // With the rule off, a bound.
  ClassifyOptions off = Options();
  off.axis_over_bounded_bic = 0;
  EXPECT_EQ(ClassifyByModelSelection({turned, held}, shape, off).constraint.type,
            ConstraintType::kBounded);
}

TEST(ClassifyTest, ABodyStoppedBothWaysWithinAFewMillimetresIsHeldWhereItStands) {
  std::mt19937_64 rng(8);
  const ClassifyOptions o = Options();
  const Eigen::Vector2d c(0.1, 0.05);
  // Pushed through its centroid along +x and then back, stopped both ways
  // `each_m` from where the scan saw it, turning by `turn` each time.
  auto push = [&](const Eigen::Vector2d& from, double along, double turn) {
    PushObservation p =
        Observe(AboutPoint(turn, from, {along, 0}), {along > 0 ? 1.0 : -1.0, 0}, &rng, from);
    p.through_centroid = true;
    p.blocked = true;
    p.end_speed_ratio = 0;
    p.finger_travel_m = std::abs(along);
    return p;
  };
  auto both_ways = [&](double each_m, double turn) {
    const PushObservation out = push(c, each_m, turn);
    const PushObservation back = push(c + Eigen::Vector2d(each_m, 0), -2 * each_m, -turn);
    return ClassifyByModelSelection({out, back}, Box(c + Eigen::Vector2d(-each_m, 0)), o);
  };
  // One way only: a bound, no surer than the cap, and the other side next.
  const auto one_way = ClassifyByModelSelection({push(c, 0.001, 0.05)}, Box(c), o);
  EXPECT_EQ(one_way.constraint.type, ConstraintType::kBounded);
  EXPECT_FALSE(one_way.settled);
  EXPECT_LE(one_way.constraint.confidence, o.tiny_bounds_confidence);
  ASSERT_TRUE(one_way.constraint.reason);
  EXPECT_NE(one_way.constraint.reason->find("moved at most"), std::string::npos)
      << *one_way.constraint.reason;
  // Both ways within 1 mm, turning: held where it stands, on an axis, no
  // surer than the cap. (Without a turn it slid along one line, for which
  // the rail rule has its own say, below.)
  const auto turned = both_ways(0.001, 0.05);
  EXPECT_EQ(turned.constraint.type, ConstraintType::kAxis);
  EXPECT_TRUE(turned.settled);
  EXPECT_LE(turned.constraint.confidence, o.tiny_bounds_confidence);
  ASSERT_TRUE(turned.constraint.reason);
  EXPECT_NE(turned.constraint.reason->find("no bound is that near"), std::string::npos)
      << *turned.constraint.reason;
  // Without a turn, along one line both ways: a rail across that line,
  // pressed at its side, gives as much (random-1709 at 3x: a rail pushed
  // three times along one line was fixed at 0.80). Another direction next;
  // held across it too, it is fixed.
  const auto straight = both_ways(0.001, 0.0);
  EXPECT_FALSE(straight.settled);
  EXPECT_EQ(straight.next, NextPush::kOtherDirection);
  ASSERT_TRUE(straight.constraint.reason);
  EXPECT_NE(straight.constraint.reason->find("or a rail across it"), std::string::npos)
      << *straight.constraint.reason;
  {
    const PushObservation out = push(c, 0.001, 0.0);
    const PushObservation back = push(c + Eigen::Vector2d(0.001, 0), -0.002, 0.0);
    PushObservation across = Observe(AboutPoint(0.0, c + Eigen::Vector2d(-0.001, 0), {0, 0.001}),
                                     {0, 1.0}, &rng, c + Eigen::Vector2d(-0.001, 0));
    across.through_centroid = true;
    across.blocked = true;
    across.end_speed_ratio = 0;
    across.finger_travel_m = 0.001;
    const auto held =
        ClassifyByModelSelection({out, back, across}, Box(c + Eigen::Vector2d(-0.001, 0)), o);
    EXPECT_EQ(held.constraint.type, ConstraintType::kFixed);
    EXPECT_TRUE(held.settled);
  }
  // Both ways 8 mm out: bounded, and sure of it.
  const auto wide = both_ways(0.008, 0.05);
  EXPECT_EQ(wide.constraint.type, ConstraintType::kBounded);
  EXPECT_GT(wide.constraint.confidence, 0.9);
}

TEST(ClassifyTest, AChildThatSlidOnItsCarrierAndThenTookItAlongMetABound) {
  // random-42 at 3x: pushed through its centroid over 50 mm, a bounded child
  // slid 22 mm on its rail carrier, then took the carrier 22 mm along. A free
  // child slides on its carrier, which friction barely moves (0.22 of the
  // finger's travel at most over 120 random scenes), or sticks to it.
  std::mt19937_64 rng(29);
  auto push = [&](double slide, double carrier_along) {
    // (It turned a little on the way, as pushed bodies do: not a rail.)
    PushObservation p = Observe(AboutPoint(0.1, {0.1, 0.05}, {slide, 0}), {1, 0}, &rng);
    p.through_centroid = true;
    p.finger_travel_m = 0.05;
    p.end_speed_ratio = 0.86;
    p.carrier_along_m = carrier_along;
    p.carrier_moved_m = std::abs(carrier_along);
    p.slid_on_carrier_m = slide;
    return ClassifyByModelSelection({p}, Box(Eigen::Vector2d(0.1 + slide, 0.05)), Options());
  };
  const auto took = push(0.022, 0.022);
  ExpectBoundedWithTheOtherSideNext(took);
  ASSERT_TRUE(took.constraint.reason);
  EXPECT_NE(took.constraint.reason->find("took the carrier 22.0 mm along"), std::string::npos)
      << *took.constraint.reason;
  EXPECT_LE(took.constraint.confidence, Options().dragged_stop_confidence);
  // A carrier that friction moved a little: free.
  EXPECT_EQ(push(0.04, 0.008).constraint.type, ConstraintType::kFree);
  // A child that slid most of the finger's way on it: free, whatever the carrier did.
  EXPECT_EQ(push(0.03, 0.016).constraint.type, ConstraintType::kFree);
}

TEST(ClassifyTest, APushThroughTheCentroidThatPressedHardShortOfTheForceLimitMetABound) {
  // random-2 at 3x: a bounded box checked back through its centroid slid
  // 20 mm to its bound; the force rose to 12.9 N, 21 times the 0.62 N that
  // slid it, and the finger slid off it as it turned. It kept half the
  // finger's speed to the end and had slid farther than a bound's range.
  std::mt19937_64 rng(31);
  auto push = [&](double peak, bool neighbour) {
    PushObservation p = Observe(AboutPoint(0.3, {0.1, 0.05}, {0.02, 0}), {1, 0}, &rng);
    p.through_centroid = true;
    p.finger_travel_m = 0.05;
    p.end_speed_ratio = 0.49;
    p.median_force_n = 0.62;
    p.peak_force_n = peak;
    p.stopped_by_neighbour = neighbour;
    return ClassifyByModelSelection({p}, Box(Eigen::Vector2d(0.12, 0.05)), Options());
  };
  const auto pressed = push(12.9, false);
  ExpectBoundedWithTheOtherSideNext(pressed);
  ASSERT_TRUE(pressed.constraint.reason);
  EXPECT_NE(pressed.constraint.reason->find("the force rose to 12.9 N, 21 times"),
            std::string::npos)
      << *pressed.constraint.reason;
  // A rise a free body's push also shows (3.8 times at most): free.
  EXPECT_EQ(push(2.3, false).constraint.type, ConstraintType::kFree);
  // Pressed against a neighbour: no bound of its own.
  EXPECT_EQ(push(12.9, true).constraint.type, ConstraintType::kFree);
}

TEST(ClassifyTest, ABoundSeenOnlyWhereItTouchedANeighbourIsNotSure) {
  // random-178: a thin free box flush against a rail box swung a corner into
  // it under a push with a moment, and jammed at the force limit; pushed back
  // through its centroid, it stopped against the same neighbour. Bounded at
  // 1.00, and wrong: a bound where a neighbour touches it may be the jam.
  std::mt19937_64 rng(43);
  const Eigen::Vector2d c(0.1, 0.05);
  // (The first push, with a moment, turned it: a slide without a turn both
  // ways is a rail's.)
  auto push = [&](const Eigen::Vector2d& way, double slid_m, bool touching) {
    const bool first = way.x() > 0;
    PushObservation p = Observe(AboutPoint(first ? 0.1 : 0.0, c, slid_m * way), way, &rng,
                                first ? c : c + Eigen::Vector2d(0.008, 0));
    p.through_centroid = !first;
    p.moment_arm_m = first ? 0.03 : 0.0;
    p.blocked = true;
    p.end_speed_ratio = 0.0;
    p.finger_travel_m = slid_m;
    p.stopped_touching_neighbour = touching;
    return p;
  };
  const ClassifyOptions o = Options();
  const Eigen::Vector2d now = c - Eigen::Vector2d(0.004, 0);  // after both pushes
  const auto sure = ClassifyByModelSelection(
      {push({1, 0}, 0.008, false), push({-1, 0}, 0.012, false)}, Box(now), o);
  ASSERT_EQ(sure.constraint.type, ConstraintType::kBounded);
  EXPECT_GT(sure.constraint.confidence, 0.95);
  // One stop clear of any neighbour is a bound's own: as sure.
  EXPECT_GT(ClassifyByModelSelection({push({1, 0}, 0.008, true), push({-1, 0}, 0.012, false)},
                                     Box(now), o)
                .constraint.confidence,
            0.95);
  const auto touching = ClassifyByModelSelection(
      {push({1, 0}, 0.008, true), push({-1, 0}, 0.012, true)}, Box(now), o);
  EXPECT_EQ(touching.constraint.type, ConstraintType::kBounded);
  EXPECT_NEAR(touching.constraint.confidence, o.touching_stop_confidence, 1e-9);
  ASSERT_TRUE(touching.constraint.reason);
  EXPECT_NE(touching.constraint.reason->find("it touched a neighbour at every stop"),
            std::string::npos)
      << *touching.constraint.reason;
  ClassifyOptions bad = o;
  bad.touching_stop_confidence = 1.5;
  EXPECT_NE(ClassifyByModelSelection({push({1, 0}, 0.008, true)}, Box(now), bad)
                .constraint.reason->find("touching_stop_confidence"),
            std::string::npos);
}

TEST(ClassifyTest, APushThroughTheCentroidThatStayedOnTheFingersLineButWentOffItMetABound) {
  // random-28: a bounded box checked back through its centroid ended 0.4 mm
  // from the finger's line, its centroid going 41 degrees off the finger's
  // way at 46% of its speed: along its bound. A free body the finger stays
  // centred on goes its way at its speed.
  std::mt19937_64 rng(41);
  ChildShape box = Box(Eigen::Vector2d(0.123, 0.07));
  box.friction_radius_m = 0.0387;
  auto push = [&](double end_arm_m, double heading_deg, double speed) {
    // (Turning as it went: a slide without a turn is a rail's.)
    // (Within a bound's range along the axes: 40 mm of finger.)
    const Eigen::Vector2d slide(0.04 * speed, 0.04 * speed * std::tan(heading_deg * M_PI / 180));
    PushObservation p = Observe(AboutPoint(0.3, box.centroid, slide), {1, 0}, &rng);
    p.through_centroid = true;
    p.finger_travel_m = 0.04;
    p.end_speed_ratio = speed;
    p.end_heading_rad = heading_deg * M_PI / 180;
    p.end_arm_m = end_arm_m;
    return p;
  };
  ClassifyOptions unchecked = Options();
  unchecked.check_slide_bounded = 1;  // (a slide may lie short of a bound: not checked here)
  const auto v = ClassifyByModelSelection({push(0.0004, 41, 0.46)}, box, unchecked);
  ExpectBoundedWithTheOtherSideNext(v);
  // A finger with no grip pushes a free body off its line along an oblique face.
  EXPECT_NEAR(v.constraint.confidence, unchecked.off_centre_stop_confidence, 1e-9);
  ASSERT_TRUE(v.constraint.reason);
  EXPECT_NE(
      v.constraint.reason->find("stayed 0.4 mm from the finger's line but went off at 41 "
                                "degrees at 46% of the finger's speed: it slid along a bound"),
      std::string::npos)
      << *v.constraint.reason;
  // random-223: a bounded box checked back through its centroid ended 0.12
  // friction radii off the finger's line, 31 degrees off its way at 53%.
  ExpectBoundedWithTheOtherSideNext(
      ClassifyByModelSelection({push(0.0047, 31, 0.53)}, box, unchecked));
  // Turned under the finger (0.3 friction radii off its line at the end),
  // nearer the finger's way (as a finger with no grip pushes a free body
  // along an oblique face's normal), or keeping up with the finger: free.
  for (const auto& p : {push(0.012, 41, 0.46), push(0.0004, 25, 0.42), push(0.0004, 41, 0.7)}) {
    const auto free = ClassifyByModelSelection({p}, box, unchecked);
    EXPECT_EQ(free.constraint.type, ConstraintType::kFree) << *free.constraint.reason;
  }
  ClassifyOptions bad = unchecked;
  bad.centred_aside_ratio = 2;
  EXPECT_NE(ClassifyByModelSelection({push(0.0004, 41, 0.46)}, box, bad)
                .constraint.reason->find("centred_aside_ratio"),
            std::string::npos);
}

TEST(ClassifyTest, APushThroughTheCentroidThatTheChildDidNotKeepUpWithIsABound) {
  // random-23: the child met its bound and the finger pushed child and rail
  // carrier on together. The end speed, taken in the world because the
  // carrier's marks were hidden in a frame, looked brisk; relative to its
  // carrier the child went 1 mm over 50 mm of finger.
  std::mt19937_64 rng(11);
  PushObservation turned = Observe(AboutPoint(0.3, {0.12, 0.06}, {0.004, 0}), {1, 0}, &rng);
  turned.end_speed_ratio = 0.2;
  turned.finger_travel_m = 0.04;
  // Pushed 50 mm along +x through the centroid, it slid `slid_m`, and its end
  // looked brisk.
  auto along_x = [&](double slid_m) {
    model::Motion2 slide;
    slide.t = {slid_m, 0};
    PushObservation p = Observe(slide, {1, 0}, &rng);
    p.through_centroid = true;
    p.end_speed_ratio = 0.6;
    p.finger_travel_m = 0.05;
    return p;
  };
  const auto held = ClassifyByModelSelection({turned, along_x(0.001)}, Box(), Options());
  EXPECT_EQ(held.constraint.type, ConstraintType::kBounded);
  EXPECT_LT(held.next_direction.x(), -0.99);  // its other side is next

  // Held back by a neighbour it was pushed into (random-11: a free box pushed
  // back into an axis neighbour it stood flush against): no bound of its own.
  PushObservation into_neighbour = along_x(0.001);
  into_neighbour.stopped_by_neighbour = true;
  EXPECT_EQ(ClassifyByModelSelection({turned, into_neighbour}, Box(), Options()).constraint.type,
            ConstraintType::kFree);

  // Kept up with the finger: free.
  const auto free = ClassifyByModelSelection({turned, along_x(0.045)}, Box(), Options());
  EXPECT_EQ(free.constraint.type, ConstraintType::kFree);
  EXPECT_TRUE(free.settled);
}

TEST(ClassifyTest, AStopOnlyInACheckPushThatPassedBesideTheCentroidIsABoundOnlyLikely) {
  // random-120 at 3x: the check push through a free box's centroid had to
  // pass 8.9 mm beside it (its way was blocked), turned it, kept 20% of the
  // finger, and was called bounded at 1.00. At that arm a free body keeps at
  // most c^2 / (a^2 + c^2) of the finger (c 13.4 mm: 69%), less where the
  // finger slides along a face.
  std::mt19937_64 rng(37);
  PushObservation turned = Observe(AboutPoint(0.3, {0.12, 0.06}, {0.004, 0}), {1, 0}, &rng);
  turned.end_speed_ratio = 0.2;  // a doubt: a bound or a turn
  turned.finger_travel_m = 0.04;
  PushObservation check = Observe(AboutPoint(0.1, {0.1, 0.05}, {0.01, 0}), {1, 0}, &rng);
  check.through_centroid = true;
  check.end_speed_ratio = 0.2;
  check.finger_travel_m = 0.05;
  check.moment_arm_m = 0.0089;
  check.end_arm_m = 0.002;
  ChildShape shape = Box();
  shape.friction_radius_m = 0.0134;
  const auto beside = ClassifyByModelSelection({turned, check}, shape, Options());
  EXPECT_EQ(beside.constraint.type, ConstraintType::kBounded);
  EXPECT_NEAR(beside.constraint.confidence, Options().off_centre_stop_confidence, 1e-9);
  ASSERT_TRUE(beside.constraint.reason);
  EXPECT_NE(beside.constraint.reason->find("8.9 mm beside its centroid"), std::string::npos);
  // Planned through it, but it turned under the finger and the push ended
  // beside it (random-12 under a finger with no grip: 28 mm, c 24.6 mm), or
  // its end was not seen: no surer.
  PushObservation ended_beside = check, end_unseen = check;
  ended_beside.moment_arm_m = 0.0006;
  ended_beside.end_arm_m = 0.0283;
  end_unseen.moment_arm_m = 0.0006;
  end_unseen.end_arm_m.reset();
  const auto turned_off = ClassifyByModelSelection({turned, ended_beside}, shape, Options());
  EXPECT_EQ(turned_off.constraint.type, ConstraintType::kBounded);
  EXPECT_NEAR(turned_off.constraint.confidence, Options().off_centre_stop_confidence, 1e-9);
  EXPECT_NE(turned_off.constraint.reason->find("ended 28.3 mm beside it"), std::string::npos);
  const auto unseen = ClassifyByModelSelection({turned, end_unseen}, shape, Options());
  EXPECT_NEAR(unseen.constraint.confidence, Options().off_centre_stop_confidence, 1e-9);
  EXPECT_NE(unseen.constraint.reason->find("end was not seen"), std::string::npos);
  // Through it to the end, but its centroid went off at 35 degrees: the face
  // was oblique to the finger, and the force missed the centroid (random-100
  // at 3x under a finger with no grip).
  PushObservation oblique = check;
  oblique.moment_arm_m = 0.0;
  oblique.end_heading_rad = 35 * M_PI / 180;
  const auto slanted = ClassifyByModelSelection({turned, oblique}, shape, Options());
  EXPECT_EQ(slanted.constraint.type, ConstraintType::kBounded);
  EXPECT_NEAR(slanted.constraint.confidence, Options().off_centre_stop_confidence, 1e-9);
  EXPECT_NE(slanted.constraint.reason->find("went off at 35 degrees"), std::string::npos)
      << *slanted.constraint.reason;
  // Straight through it to the end, or stopped by the force limit: as sure
  // as the fit.
  PushObservation straight = check, blocked = check;
  straight.moment_arm_m = 0.001;
  blocked.blocked = true;
  for (const auto& p : {straight, blocked})
    EXPECT_GT(ClassifyByModelSelection({turned, p}, shape, Options()).constraint.confidence, 0.99);
  ClassifyOptions oblique_bad = Options();
  oblique_bad.off_line_heading_rad = 2;
  EXPECT_NE(ClassifyByModelSelection({turned, check}, shape, oblique_bad)
                .constraint.reason->find("off_line_heading_rad"),
            std::string::npos);
  ClassifyOptions bad = Options();
  bad.off_centre_arm_ratio = 0;
  EXPECT_NE(ClassifyByModelSelection({turned, check}, shape, bad)
                .constraint.reason->find("off_centre_arm_ratio"),
            std::string::npos);
}

// A push through the centroid of Box() along `dir`, by `m`, that kept
// `ratio` of the finger's speed over 5 cm and ended `end_arm_m` beside it.
PushObservation ThroughCentroid(const model::Motion2& m, const Eigen::Vector2d& dir, double ratio,
                                double end_arm_m, std::mt19937_64* rng) {
  PushObservation p = Observe(m, dir, rng);
  p.through_centroid = true;
  p.end_speed_ratio = ratio;
  p.finger_travel_m = 0.05;
  p.moment_arm_m = 0.0006;
  p.end_arm_m = end_arm_m;
  return p;
}

TEST(ClassifyTest, ASlowdownWhereItTurnedUnderTheFingerIsPushedAgainTheSameWay) {
  // random-493 at 3x: a free box slid 15 mm under a push with a moment, was
  // checked back through its centroid, turned under the finger (the push
  // ended 22.6 mm beside it) and slowed to 28%: bounded at 0.85, and wrong.
  std::mt19937_64 rng(41);
  ChildShape shape = Box();
  shape.friction_radius_m = 0.0134;
  PushObservation slide = Observe(AboutPoint(0.1, {0.1, 0.05}, {0.012, 0}), {1, 0}, &rng);
  slide.end_speed_ratio = 0.5;
  slide.finger_travel_m = 0.04;
  slide.moment_arm_m = 0.02;
  const PushObservation back =
      ThroughCentroid(AboutPoint(0.05, {0.1, 0.05}, {-0.008, 0}), {-1, 0}, 0.2, 0.0226, &rng);
  const auto slowed = ClassifyByModelSelection({slide, back}, shape, Options());
  EXPECT_EQ(slowed.constraint.type, ConstraintType::kBounded);
  EXPECT_FALSE(slowed.settled);
  EXPECT_EQ(slowed.next, NextPush::kBoundedSide);
  EXPECT_LT(slowed.next_direction.x(), -0.99);  // the same way as the slowdown
  EXPECT_NE(slowed.constraint.reason->find("the same way"), std::string::npos);
  // The same way again, straight through it: it went on, so nothing held it.
  const PushObservation went_on =
      ThroughCentroid(AboutPoint(0.0, {0.1, 0.05}, {-0.04, 0}), {-1, 0}, 0.9, 0.002, &rng);
  const auto free = ClassifyByModelSelection({slide, back, went_on}, shape, Options());
  EXPECT_EQ(free.constraint.type, ConstraintType::kFree);
  EXPECT_TRUE(free.settled);
  EXPECT_NE(free.constraint.reason.value_or("").find("went on"), std::string::npos)
      << free.constraint.reason.value_or("");
  // Held at the force limit instead: a bound, as sure as the fit.
  PushObservation held =
      ThroughCentroid(AboutPoint(0.0, {0.1, 0.05}, {-0.0002, 0}), {-1, 0}, 0.0, 0.001, &rng);
  held.blocked = true;
  const auto bound = ClassifyByModelSelection({slide, back, held}, shape, Options());
  EXPECT_EQ(bound.constraint.type, ConstraintType::kBounded);
  EXPECT_TRUE(bound.settled);
  EXPECT_GT(bound.constraint.confidence, 0.99);
  // A slowdown in a push that ended on its line is a stop as it was: no
  // third push.
  PushObservation straight = back;
  straight.end_arm_m = 0.001;
  const auto stopped = ClassifyByModelSelection({slide, straight}, shape, Options());
  EXPECT_EQ(stopped.constraint.type, ConstraintType::kBounded);
  EXPECT_TRUE(stopped.settled);
}

TEST(ClassifyTest, AStopRelativeToACarrierThatMovedWithItIsABoundOnlyLikely) {
  // random-90 obj7: a free child pushed through its centroid dragged its free
  // carrier along by friction and kept up with only a fifth of the finger
  // relative to it. Such stops were bounds 29 times in 32 over 120 scenes.
  std::mt19937_64 rng(14);
  // A push with a moment turned and slid it: free, or bounded.
  PushObservation turned = Observe(AboutPoint(0.3, {0.12, 0.06}, {0.004, 0}), {1, 0}, &rng);
  turned.end_speed_ratio = 0.2;
  turned.finger_travel_m = 0.04;
  turned.carrier_moved_m = 0.01;
  auto stop = [&](double direction, double carrier_moved_m) {
    model::Motion2 slide;
    slide.t = {direction * 0.004, 0};
    PushObservation p = Observe(slide, {direction, 0}, &rng);
    p.through_centroid = true;
    p.end_speed_ratio = 0.2;
    p.finger_travel_m = 0.04;
    p.carrier_moved_m = carrier_moved_m;
    return p;
  };
  const auto dragged =
      ClassifyByModelSelection({turned, stop(1, 0.02), stop(-1, 0.02)}, Box(), Options());
  EXPECT_EQ(dragged.constraint.type, ConstraintType::kBounded);
  EXPECT_TRUE(dragged.settled);
  EXPECT_LE(dragged.constraint.confidence, Options().dragged_stop_confidence);
  ASSERT_TRUE(dragged.constraint.reason);
  EXPECT_NE(dragged.constraint.reason->find("carrier that moved with it"), std::string::npos)
      << *dragged.constraint.reason;
  EXPECT_LT(Options().dragged_stop_confidence, 0.9);  // never counted as confident
  // One stop against a carrier that stayed put is a bound for sure.
  const auto held =
      ClassifyByModelSelection({turned, stop(1, 0.02), stop(-1, 0.0)}, Box(), Options());
  EXPECT_EQ(held.constraint.type, ConstraintType::kBounded);
  EXPECT_GT(held.constraint.confidence, 0.95);
  // A carrier that crept by less than the threshold changes nothing.
  const auto crept =
      ClassifyByModelSelection({turned, stop(1, 0.001), stop(-1, 0.001)}, Box(), Options());
  EXPECT_GT(crept.constraint.confidence, 0.95);
}

TEST(ClassifyTest, MarksThatNoRigidMotionExplainsMakeNoConfidentVerdict) {
  // random-103: the scan took an axis and a free box beside it as one, and
  // only one of the marks was on the box, too few to split it off. Whatever
  // class fits best, the marks say the node is not one body.
  std::mt19937_64 rng(15);
  auto obs = Observe(AboutPoint(0.15, {0.13, 0.07}, {0.03, 0.004}), {1, 0}, &rng);
  const auto rigid = ClassifyByModelSelection({obs}, Box(), Options());
  ASSERT_EQ(rigid.constraint.type, ConstraintType::kFree);
  EXPECT_GT(rigid.constraint.confidence, 0.95);
  obs.before.push_back({0.16, 0.05});  // a fifth mark, on a body that went its own way
  obs.after.push_back({0.163, 0.052});
  const auto two = ClassifyByModelSelection({obs}, Box(), Options());
  EXPECT_LE(two.constraint.confidence, Options().non_rigid_confidence);
  ASSERT_TRUE(two.constraint.reason);
  EXPECT_NE(two.constraint.reason->find("not move as one rigid body"), std::string::npos)
      << *two.constraint.reason;
  EXPECT_LT(Options().non_rigid_confidence, 0.9);  // never counted as confident
}

TEST(ClassifyTest, AChildOfAnUnseenCarrierTakenAsStillIsNoSurerThanThatCarriersFixed) {
  std::mt19937_64 rng(12);
  auto obs = Observe(AboutPoint(0.15, {0.13, 0.07}, {0.03, 0.004}), {1, 0}, &rng);
  obs.carrier_still_confidence = 0.5;  // round and never turned: fixed, or an axis
  const auto v = ClassifyByModelSelection({obs}, Box(), Options());
  EXPECT_EQ(v.constraint.type, ConstraintType::kFree);
  EXPECT_TRUE(v.settled);
  EXPECT_LE(v.constraint.confidence, 0.5);
  ASSERT_TRUE(v.constraint.reason);
  EXPECT_NE(v.constraint.reason->find("carrier's motion was not seen"), std::string::npos)
      << *v.constraint.reason;
  // A carrier surely fixed costs nothing.
  obs.carrier_still_confidence = 1.0;
  EXPECT_GT(ClassifyByModelSelection({obs}, Box(), Options()).constraint.confidence, 0.95);
}

// A free verdict that an assumption capped: still free and settled, no more
// confident than `limit`, and its reason says why (names `why`).
void ExpectCappedFree(const Verdict& v, double limit, const std::string& why) {
  EXPECT_EQ(v.constraint.type, ConstraintType::kFree);
  EXPECT_TRUE(v.settled);
  EXPECT_LE(v.constraint.confidence, limit);
  ASSERT_TRUE(v.constraint.reason);
  EXPECT_NE(v.constraint.reason->find(why), std::string::npos) << *v.constraint.reason;
}

TEST(ClassifyTest, AVerdictOnAnOutlinesMotionIsNoSurerThanTheOutline) {
  // The same clear slide, once from marks and once from the outline in range
  // images: an outline fit can settle in a wrong turn that its residual does
  // not show, so the verdict is capped, with the reason.
  std::mt19937_64 rng(13);
  auto obs = Observe(AboutPoint(0.15, {0.13, 0.07}, {0.03, 0.004}), {1, 0}, &rng);
  const auto by_marks = ClassifyByModelSelection({obs}, Box(), Options());
  ASSERT_EQ(by_marks.constraint.type, ConstraintType::kFree);
  EXPECT_GT(by_marks.constraint.confidence, 0.95);
  obs.outline_tracked = true;
  ExpectCappedFree(ClassifyByModelSelection({obs}, Box(), Options()), Options().outline_confidence,
                   "outline");
  EXPECT_LT(Options().outline_confidence, 0.9);  // never counted as confident
}

TEST(ClassifyTest, AProbabilityOptionOutsideZeroToOneIsRefusedByName) {
  std::string why;
  EXPECT_TRUE(ClassifyOptions{}.IsValid(&why)) << why;
  const std::pair<double ClassifyOptions::*, const char*> probabilities[] = {
      {&ClassifyOptions::outline_confidence, "outline_confidence"},
      {&ClassifyOptions::check_slide_bounded, "check_slide_bounded"},
      {&ClassifyOptions::bounded_prior, "bounded_prior"},
      {&ClassifyOptions::bounded_prior_on_carrier, "bounded_prior_on_carrier"},
      {&ClassifyOptions::held_both_ways_confidence, "held_both_ways_confidence"},
      {&ClassifyOptions::still_once_confidence, "still_once_confidence"},
      {&ClassifyOptions::took_carrier_share, "took_carrier_share"},
      {&ClassifyOptions::took_carrier_child_share, "took_carrier_child_share"},
      {&ClassifyOptions::axis_over_bounded_confidence, "axis_over_bounded_confidence"},
  };
  for (const auto& [field, name] : probabilities) {
    for (const double bad : {-0.1, 1.5, std::nan("")}) {
      ClassifyOptions o;
      o.*field = bad;
      EXPECT_FALSE(o.IsValid(&why)) << name << " = " << bad;
      EXPECT_NE(why.find(name), std::string::npos) << why;
    }
  }
  const std::pair<double ClassifyOptions::*, const char*> others[] = {
      {&ClassifyOptions::still_once_min_arm_m, "still_once_min_arm_m"},    // >= 0
      {&ClassifyOptions::held_force_min_n, "held_force_min_n"},            // >= 0
      {&ClassifyOptions::axis_over_bounded_bic, "axis_over_bounded_bic"},  // >= 0
      {&ClassifyOptions::held_force_ratio, "held_force_ratio"},            // > 1
  };
  for (const auto& [field, name] : others) {
    for (const double bad : {-0.001, std::nan("")}) {
      ClassifyOptions o;
      o.*field = bad;
      EXPECT_FALSE(o.IsValid(&why)) << name << " = " << bad;
      EXPECT_NE(why.find(name), std::string::npos) << why;
    }
  }
  ClassifyOptions o;
  o.held_force_ratio = 1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("held_force_ratio"), std::string::npos) << why;
}

TEST(ClassifyTest, AFreeSlideThatANeighbourStoppedLeavesABoundBeyondItPossible) {
  // random-50 under occluded marks at 3x: a bounded box pushed back into its
  // neighbour; the explorer took the stop as the neighbour's, and the slide
  // that far made it free at 0.90.
  std::mt19937_64 rng(50);
  PushObservation slid = Observe(AboutPoint(0.15, {0.13, 0.07}, {0.03, 0.004}), {1, 0}, &rng);
  const auto clear = ClassifyByModelSelection({slid}, Box(), Options());
  ASSERT_EQ(clear.constraint.type, ConstraintType::kFree);
  ASSERT_GT(clear.constraint.confidence, Options().neighbour_stop_confidence);
  slid.stopped_by_neighbour = true;
  const auto against = ClassifyByModelSelection({slid}, Box(), Options());
  EXPECT_EQ(against.constraint.type, ConstraintType::kFree);
  EXPECT_DOUBLE_EQ(against.constraint.confidence, Options().neighbour_stop_confidence);
  ASSERT_TRUE(against.constraint.reason);
  EXPECT_NE(against.constraint.reason->find("a neighbour stopped it"), std::string::npos);
  ClassifyOptions bad = Options();
  bad.neighbour_stop_confidence = 1.5;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("neighbour_stop_confidence"), std::string::npos) << why;
}

TEST(ClassifyTest, AVerdictOnARoundCarrierWhoseTurnWasNotSeenIsAGuess) {
  // The carrier's translation came from its round outline and its turn was
  // taken as none: the child's relative motion is that assumption's.
  std::mt19937_64 rng(9);
  auto obs = Observe(AboutPoint(0.15, {0.13, 0.07}, {0.03, 0.004}), {1, 0}, &rng);
  const auto seen = ClassifyByModelSelection({obs}, Box(), Options());
  ASSERT_EQ(seen.constraint.type, ConstraintType::kFree);
  EXPECT_GT(seen.constraint.confidence, 0.95);
  obs.carrier_turn_assumed = true;
  obs.turn_seen = false;
  ExpectCappedFree(ClassifyByModelSelection({obs}, Box(), Options()),
                   Options().round_fixed_confidence, "carrier");
}

TEST(ClassifyTest, ATurnWhoseCentreWanderedDuringThePushIsNotAnAxis) {
  // Before and after alike: a turn about the centroid. What the frames in
  // between showed decides.
  std::mt19937_64 rng(10);
  const Eigen::Vector2d c(0.1, 0.05);
  auto obs = Observe(AboutPoint(0.3, c), {0, 1}, &rng);
  obs.pivot_drift_m = 0.00001;  // as a pinned body's, measured
  EXPECT_EQ(ClassifyByModelSelection({obs}, Box(c), Options()).constraint.type,
            ConstraintType::kAxis);
  obs.pivot_drift_m = 0.014;  // slid to a stop, then turned
  EXPECT_NE(ClassifyByModelSelection({obs}, Box(c), Options()).constraint.type,
            ConstraintType::kAxis);
}

// The scan may put a covered carrier's centroid several mm off its pin
// (random-117: 6 mm). A turn about one point that stayed put over the push
// puts the centre there; without the frames' word the centroid decides.
TEST(ClassifyTest, ATurnAboutAPointThatStayedPutIsAnAxisThereWhateverTheScannedCentroid) {
  std::mt19937_64 rng(11);
  const Eigen::Vector2d pin(0.1, 0.05);
  ChildShape scanned = Box(pin + Eigen::Vector2d(0.006, 0.0));
  scanned.friction_radius_m = 0.024;
  auto obs = Observe(AboutPoint(0.6, pin), {0, 1}, &rng, pin);
  EXPECT_NE(ClassifyByModelSelection({obs}, scanned, Options()).constraint.type,
            ConstraintType::kAxis);
  obs.pivot_drift_m = 0.0006;  // as measured on random-117's pinned box
  const auto v = ClassifyByModelSelection({obs}, scanned, Options());
  EXPECT_EQ(v.constraint.type, ConstraintType::kAxis);
  EXPECT_LT((v.constraint.center - pin).norm(), 5e-4);
  // A small turn about a steady point tells nothing of a pin.
  auto small = Observe(AboutPoint(0.1, pin), {0, 1}, &rng, pin);
  small.pivot_drift_m = 0.0006;
  EXPECT_NE(ClassifyByModelSelection({small}, scanned, Options()).constraint.type,
            ConstraintType::kAxis);
  // A finger with no grip turns a free body about a steady point a friction
  // radius or more away.
  const Eigen::Vector2d far = scanned.centroid + Eigen::Vector2d(0.0, 0.026);
  auto gripless = Observe(AboutPoint(0.6, far), {0, 1}, &rng, scanned.centroid);
  gripless.pivot_drift_m = 0.0006;
  EXPECT_NE(ClassifyByModelSelection({gripless}, scanned, Options()).constraint.type,
            ConstraintType::kAxis);
  ClassifyOptions bad = Options();
  bad.axis_steady_pivot_m = 0.01;  // above axis_pivot_drift_m
  EXPECT_NE(
      ClassifyByModelSelection({obs}, scanned, bad).constraint.reason->find("axis_steady_pivot_m"),
      std::string::npos);
}

TEST(ClassifyTest, TooFewMarksLeaveTheArcUnknownWithTheReason) {
  PushObservation o;
  o.before = {{0, 0}};
  o.after = {{0.01, 0}};
  const auto v = ClassifyByModelSelection({o}, Box(), Options());
  EXPECT_EQ(v.constraint.type, ConstraintType::kUnknown);
  EXPECT_FALSE(v.settled);
  EXPECT_NE(v.constraint.reason->find("at least 2"), std::string::npos);
  EXPECT_EQ(ClassifyByModelSelection({}, Box(), Options()).constraint.reason, "not pushed yet");
}

TEST(ClassifyTest, TheScaleErrorOfALongRideIsNotARelativeMotion) {
  // A glued top riding 3 cm on its carrier: its marks, put on a plane 1 mm
  // off, seem to slide 30 um relative to it; that is not a rail.
  std::mt19937_64 rng(7);
  model::Motion2 drift;
  drift.t = {3e-5, 0};
  PushObservation a = Observe(drift, {1, 0}, &rng), b = Observe(drift, {0, 1}, &rng);
  a.world_motion_m = b.world_motion_m = 0.03;
  const auto v = ClassifyByModelSelection({a, b}, Box(), Options());
  EXPECT_EQ(v.constraint.type, ConstraintType::kFixed);
}

TEST(ClassifyTest, ThePaperBaselineMissesMotionsUnderFiveMillimetres) {
  std::mt19937_64 rng(8);
  const auto obs = Observe(AboutPoint(0.05, {0.13, 0.07}, {0.002, 0.001}), {1, 0}, &rng);
  EXPECT_EQ(ClassifyByModelSelection({obs}, Box(), Options()).constraint.type,
            ConstraintType::kFree);
  const auto paper = ClassifyPaper({obs}, Box(), Options());
  EXPECT_NE(paper.constraint.type, ConstraintType::kFree);
}

TEST(ClassifyTest, BadOptionsAreNamed) {
  ClassifyOptions o;
  o.sigma_m = 0;
  EXPECT_NE(ClassifyByModelSelection({}, Box(), o).constraint.reason->find("sigma_m"),
            std::string::npos);
  o = ClassifyOptions{};
  o.dragged_stop_confidence = 1.5;
  EXPECT_NE(
      ClassifyByModelSelection({}, Box(), o).constraint.reason->find("dragged_stop_confidence"),
      std::string::npos);
}

// --- Planning --------------------------------------------------------------

model::Model OneBox(double sx, double sy, const Eigen::Vector2d& c = {0, 0}) {
  model::Model m;
  m.scene = "t";
  m.nodes = {model::Node::Floor(), model::Node::FreeSpace()};
  model::Node n;
  n.id = "o1";
  n.centroid = {c.x(), c.y(), 0.02};
  n.top_height = 0.04;
  n.footprint = {c + Eigen::Vector2d(-sx / 2, -sy / 2), c + Eigen::Vector2d(sx / 2, -sy / 2),
                 c + Eigen::Vector2d(sx / 2, sy / 2), c + Eigen::Vector2d(-sx / 2, sy / 2)};
  m.nodes.push_back(n);
  model::Arc a = model::Arc::Support(model::kFloorId, "o1");
  a.contact_height = 0.0;
  a.free_space = Polygon2{{-0.3, -0.3}, {0.3, -0.3}, {0.3, 0.3}, {-0.3, 0.3}};
  m.arcs.push_back(a);
  return m;
}

// The planner asks how far a point is from a footprint for every 2 mm of
// every finger path; that case has a path of its own. It must agree with
// the general polygon case (the point as a polygon of two equal vertices)
// inside, on and outside random convex footprints, either way round.
TEST(PlannerTest, APointsDistanceToAFootprintAgreesWithThePolygonCase) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.06, 0.06);
  int inside = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Polygon2 cloud;
    for (int i = 0; i < 12; ++i) cloud.push_back({u(rng), 0.6 * u(rng)});
    const Polygon2 hull = decompose::ConvexHull(cloud);
    const Eigen::Vector2d p(1.5 * u(rng), 1.5 * u(rng));
    Eigen::Vector2d on_hull, on_point, general_on_hull;
    const double fast = decompose::ConvexDistance(hull, Polygon2{p}, &on_hull, &on_point);
    const double general = decompose::ConvexDistance(hull, Polygon2{p, p}, &general_on_hull);
    EXPECT_NEAR(fast, general, 1e-12) << "trial " << trial;
    EXPECT_NEAR(decompose::ConvexDistance(Polygon2{p}, hull), fast, 1e-12) << "trial " << trial;
    EXPECT_EQ(on_point, p);
    EXPECT_NEAR((on_hull - p).norm(), fast, 1e-12) << "trial " << trial;
    if (fast > 0) {
      EXPECT_NEAR((on_hull - general_on_hull).norm(), 0.0, 1e-12) << "trial " << trial;
    }
    inside += fast == 0;
  }
  EXPECT_GT(inside, 20);  // the points fell inside as well as outside
  EXPECT_LT(inside, 280);
}

TEST(PlannerTest, TheFirstPushHasTheLargestMomentAndStartsOutside) {
  const model::Model m = OneBox(0.12, 0.06);
  const auto p = PlanPush(m, "o1", {});
  ASSERT_TRUE(p.ok()) << p.error;
  // Against a long face, well off the centre.
  EXPECT_GT(std::abs(p.value->direction.y()), 0.8);
  EXPECT_GT(p.value->moment_arm_m, 0.03);
  EXPECT_NEAR(p.value->start.z(), 0.02, 1e-9);
  const auto& fp = m.nodes[2].footprint;
  EXPECT_FALSE(PolygonContains(fp, p.value->start.head<2>()));
  EXPECT_GT(std::abs(p.value->start.y()), 0.03 + 0.005);
  EXPECT_TRUE(p.value->keeps_free_space);
}

TEST(PlannerTest, ANewDirectionIsFarFromTheOnesTried) {
  const model::Model m = OneBox(0.1, 0.1);
  PushIntent i;
  i.kind = PushIntent::Kind::kNewDirection;
  i.avoid = {{1, 0}};
  const auto p = PlanPush(m, "o1", i);
  ASSERT_TRUE(p.ok()) << p.error;
  EXPECT_LT(std::abs(p.value->direction.x()), 0.5 + 1e-9);
}

TEST(PlannerTest, APushOnTheFarPartMeetsItFarFromTheEarlierContactAndNotTowardsIt) {
  // Two flush boxes merged into one 120 x 40 mm node, held where the first
  // push met its left end (random-576): the next push must meet the node far
  // from there, and not drive the far part into the part that held.
  const model::Model m = OneBox(0.12, 0.04);
  const Eigen::Vector2d held(-0.05, -0.02);
  PushIntent i;
  i.kind = PushIntent::Kind::kNewDirection;
  i.avoid = {{0, 1}};
  const auto unguided = PlanPush(m, "o1", i);
  ASSERT_TRUE(unguided.ok()) << unguided.error;
  i.far_from = held;
  const auto p = PlanPush(m, "o1", i);
  ASSERT_TRUE(p.ok()) << p.error;
  double far_reach = 0;
  for (const auto& v : m.nodes[2].footprint) far_reach = std::max(far_reach, (v - held).norm());
  EXPECT_GE((p.value->contact - held).norm(), 0.6 * far_reach - 1e-9);
  EXPECT_LE(p.value->direction.dot((held - p.value->contact).normalized()), 0.5 + 1e-9);
  EXPECT_GT(p.value->contact.x(), 0.0) << "on the right half";
  EXPECT_GT(p.value->moment_arm_m, 0.02) << "still with a moment";
  // (Left to itself, the planner met it at the held end's side.)
  EXPECT_LT((unguided.value->contact - held).norm(), 0.6 * far_reach);
}

TEST(PlannerTest, ThroughTheCentroidHasNoMoment) {
  PushIntent i;
  i.kind = PushIntent::Kind::kThroughCentroid;
  i.direction = {0, -1};
  const auto p = PlanPush(OneBox(0.1, 0.06), "o1", i);
  ASSERT_TRUE(p.ok()) << p.error;
  EXPECT_LT(p.value->moment_arm_m, 1e-6);
  EXPECT_GT(p.value->start.y(), 0.03);
}

TEST(PlannerTest, TheApproachAvoidsANeighbour) {
  model::Model m = OneBox(0.06, 0.06);
  // A tall neighbour right next to it in +y.
  model::Node n = m.nodes[2];
  n.id = "o2";
  for (auto& p : n.footprint) p.y() += 0.065;
  m.nodes.push_back(n);
  model::Arc a = m.arcs[0];
  a.child = "o2";
  m.arcs.push_back(a);
  for (int k = 0; k < 3; ++k) {
    PushIntent i;
    i.kind = k == 0 ? PushIntent::Kind::kMaxMoment : PushIntent::Kind::kNewDirection;
    i.avoid = {{1, 0}};
    const auto p = PlanPush(m, "o1", i);
    ASSERT_TRUE(p.ok()) << p.error;
    // Never from between the two, never pushing o1 into o2.
    EXPECT_FALSE(p.value->start.y() > 0.03 && p.value->start.y() < 0.035);
    EXPECT_LE(p.value->direction.y(), 0.5);
  }
}

// A box with a neighbour on the floor beside it.
model::Model BoxAndNeighbour(const Polygon2& neighbour) {
  model::Model m = OneBox(0.04, 0.04);
  model::Node n = m.nodes[2];
  n.id = "o2";
  n.footprint = neighbour;
  m.nodes.push_back(n);
  model::Arc a = m.arcs[0];
  a.child = "o2";
  m.arcs.push_back(a);
  return m;
}

// Whether a push through the centroid along `d` may go its whole 50 mm.
bool ClearFor50mm(const model::Model& m, const Eigen::Vector2d& d) {
  PushIntent i;
  i.kind = PushIntent::Kind::kThroughCentroid;
  i.direction = d;
  i.travel_m = 0.05;
  const auto p = PlanPush(m, "o1", i);
  EXPECT_TRUE(p.ok()) << p.error;
  return p.ok() && p.value->keeps_free_space && p.value->travel_m >= 0.05 - 1e-12;
}

TEST(PlannerTest, APushDoesNotSweepItsObjectThroughANeighbourItWouldClearAtTheEnd) {
  // A thin neighbour 5 mm ahead in +x: 55 mm on, the box is 5 mm past it.
  const model::Model thin =
      BoxAndNeighbour({{0.025, -0.02}, {0.03, -0.02}, {0.03, 0.02}, {0.025, 0.02}});
  EXPECT_FALSE(ClearFor50mm(thin, {1, 0}));
  EXPECT_TRUE(ClearFor50mm(thin, {0, 1}));
  // A thin one flush along its +y face: a push along that face slides past
  // it, one that also presses into it does not, though both end clear.
  const model::Model flush =
      BoxAndNeighbour({{-0.02, 0.02}, {0.02, 0.02}, {0.02, 0.025}, {-0.02, 0.025}});
  EXPECT_TRUE(ClearFor50mm(flush, {1, 0}));
  EXPECT_FALSE(ClearFor50mm(flush, {0.8, 0.6}));
}

TEST(PlannerTest, AnUnknownObjectIsAnError) {
  EXPECT_NE(PlanPush(OneBox(0.1, 0.1), "o9", {}).error.find("no object \"o9\""), std::string::npos);
}

TEST(PlannerTest, RoundnessTellsDisksFromSquares) {
  Polygon2 disk, square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int k = 0; k < 40; ++k) disk.emplace_back(std::cos(k * M_PI / 20), std::sin(k * M_PI / 20));
  EXPECT_TRUE(IsRound(disk));
  EXPECT_FALSE(IsRound(square));
  EXPECT_TRUE(MayBeRound(disk));
  EXPECT_FALSE(MayBeRound(square));
  EXPECT_NEAR(MeasureRoundness(disk).circle_fill, 1.0, 0.01);
  EXPECT_NEAR(MeasureRoundness(disk).rect_fill, M_PI / 4, 0.01);
  EXPECT_NEAR(MeasureRoundness(square).circle_fill, 2 / M_PI, 1e-9);
  EXPECT_NEAR(MeasureRoundness(square).rect_fill, 1.0, 1e-9);
}

// A ghost cell the carving left beside a cylinder moves the hull's farthest
// point out by a few voxels (random-40: 41 mm for a 33 mm cylinder); the
// cylinder stays round, and a box with such a bump, at any yaw, does not
// become round.
TEST(PlannerTest, AGhostBumpKeepsADiskRoundAndABoxSquare) {
  auto hull_with_bump = [](Polygon2 p, const Eigen::Vector2d& bump) {
    p.push_back(bump);
    return decompose::ConvexHull(p);
  };
  for (int step = 0; step < 12; ++step) {
    const double yaw = step * M_PI / 12;
    const Eigen::Rotation2Dd R(yaw);
    Polygon2 disk, box;
    for (int k = 0; k < 40; ++k)
      disk.push_back(
          R * Eigen::Vector2d(0.022 * std::cos(k * M_PI / 20), 0.022 * std::sin(k * M_PI / 20)));
    for (const Eigen::Vector2d& corner :
         {Eigen::Vector2d(0.03, 0.02), Eigen::Vector2d(-0.03, 0.02), Eigen::Vector2d(-0.03, -0.02),
          Eigen::Vector2d(0.03, -0.02)})
      box.push_back(R * corner);
    // 6 mm beyond the disk's edge; 5 mm beyond the middle of the box's long side.
    const Polygon2 bumped_disk = hull_with_bump(disk, R * Eigen::Vector2d(0.0, 0.028));
    const Polygon2 bumped_box = hull_with_bump(box, R * Eigen::Vector2d(0.0, 0.025));
    EXPECT_TRUE(IsRound(decompose::ConvexHull(disk))) << "yaw " << yaw;
    EXPECT_TRUE(IsRound(bumped_disk)) << "yaw " << yaw;
    EXPECT_FALSE(IsRound(box)) << "yaw " << yaw;
    EXPECT_FALSE(IsRound(bumped_box)) << "yaw " << yaw;
  }
}

// --- Graph updates -----------------------------------------------------------

TEST(ModelUpdateTest, TwoMarkGroupsSplitANodeIntoAdjacentHalves) {
  model::Model m = OneBox(0.12, 0.06);
  m.arcs.push_back(model::Arc::Free("o1"));
  const motion::Points2 left = {{-0.05, 0.02}, {-0.05, -0.02}, {-0.01, 0.02}},
                        right = {{0.01, -0.02}, {0.05, 0.02}, {0.05, -0.02}};
  for (const auto& p : left) m.nodes[2].markers.emplace_back(p.x(), p.y(), 0.04);
  for (const auto& p : right) m.nodes[2].markers.emplace_back(p.x(), p.y(), 0.04);
  const auto s = SplitNode(&m, "o1", left, right);
  ASSERT_TRUE(s.ok()) << s.error;
  const model::Node* a = m.FindNode(s.value->kept);
  const model::Node* b = m.FindNode(s.value->added);
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(a->centroid.x(), -0.03, 1e-9);
  EXPECT_NEAR(b->centroid.x(), 0.03, 1e-9);
  EXPECT_NEAR(std::abs(SignedArea(a->footprint)), 0.06 * 0.06, 1e-9);
  EXPECT_EQ(a->markers.size(), 3u);
  EXPECT_EQ(b->markers.size(), 3u);
  int adjacent = 0, free = 0, support = 0;
  for (const auto& arc : m.arcs) {
    adjacent += arc.kind == model::ArcKind::kAdjacent;
    free += arc.kind == model::ArcKind::kFree;
    support += arc.kind == model::ArcKind::kSupport;
  }
  EXPECT_EQ(adjacent, 1);
  EXPECT_EQ(free, 2);
  EXPECT_EQ(support, 2);
}

// A push moved the top layer of what the scan saw as one box 15 mm, and a
// lower layer 20 mm tall stayed where the box was.
TEST(ModelUpdateTest, ALayerLeftBehindTakesTheSupportArcAndCarriesThePushedTop) {
  model::Model m = OneBox(0.06, 0.05);
  m.nodes[2].volume = 0.06 * 0.05 * 0.04;
  m.nodes[2].markers = {{0.01, 0.01, 0.04}, {-0.01, -0.01, 0.04}};
  model::Node beside = m.nodes[2];
  beside.id = "o2";
  beside.footprint = learn::MovePolygon(beside.footprint, AboutPoint(0, {0, 0}, {0.06, 0}));
  m.nodes.push_back(beside);
  m.arcs.push_back(model::Arc::Support(model::kFloorId, "o2"));
  m.arcs.push_back(model::Arc::Adjacent("o1", "o2"));
  m.arcs[0].constraint.type = ConstraintType::kRail;
  m.arcs[0].constraint.confidence = 0.8;
  m.arcs[0].pushes.emplace_back();
  const Polygon2 was = m.nodes[2].footprint;
  MoveNode(&m.nodes[2], AboutPoint(0, {0, 0}, {-0.015, 0}));

  EXPECT_FALSE(SplitUnder(&m, "o1", was, 0.045).ok());  // above its top
  EXPECT_FALSE(SplitUnder(&m, "o9", was, 0.02).ok());
  const auto s = SplitUnder(&m, "o1", was, 0.02);
  ASSERT_TRUE(s.ok()) << s.error;
  EXPECT_EQ(s.value->kept, "o1");
  const model::Node* low = m.FindNode(s.value->added);
  const model::Node* top = m.FindNode("o1");
  ASSERT_TRUE(low && top);
  EXPECT_EQ(low->footprint, was);
  EXPECT_NEAR(low->top_height, 0.02, 1e-12);
  EXPECT_NEAR(low->bbox_max.z(), 0.02, 1e-12);
  EXPECT_NEAR(low->centroid.z(), 0.01, 1e-12);
  EXPECT_NEAR(low->volume, 0.06 * 0.05 * 0.02, 1e-12);
  EXPECT_TRUE(low->markers.empty());  // the marks are the top layer's
  EXPECT_NEAR(top->bbox_min.z(), 0.02, 1e-12);
  EXPECT_NEAR(top->centroid.z(), 0.03, 1e-12);
  EXPECT_NEAR(top->centroid.x(), -0.015, 1e-12);
  EXPECT_NEAR(top->volume, 0.06 * 0.05 * 0.02, 1e-12);
  EXPECT_EQ(top->markers.size(), 2u);

  const model::Arc* under = m.SupportOf(low->id);
  const model::Arc* on = m.SupportOf("o1");
  ASSERT_TRUE(under && on);
  EXPECT_EQ(under->parent, model::kFloorId);
  EXPECT_EQ(under->constraint.type, ConstraintType::kUnknown);
  EXPECT_TRUE(under->pushes.empty());
  EXPECT_EQ(on->parent, low->id);  // what the push showed is the top's, on the lower layer
  EXPECT_EQ(on->constraint.type, ConstraintType::kRail);
  EXPECT_EQ(on->pushes.size(), 1u);
  EXPECT_NEAR(on->contact_height.value_or(0), 0.02, 1e-12);
  // The neighbour on the floor touches the lower layer now.
  bool low_beside = false, top_beside = false;
  for (const auto& a : m.arcs) {
    if (a.kind != model::ArcKind::kAdjacent) continue;
    low_beside = low_beside || (a.a == low->id && a.b == "o2") || (a.b == low->id && a.a == "o2");
    top_beside = top_beside || a.a == "o1" || a.b == "o1";
  }
  EXPECT_TRUE(low_beside);
  EXPECT_FALSE(top_beside);
}

// The scan stood a box 60 mm tall on the floor, carved down to it under its
// overhang, beside the low box (40 mm) it really stands on, whose footprint
// is the crescent it left in view: a push of the low box took it along.
TEST(ModelUpdateTest, ABoxThatRodeOnALowerOneStandsOnIt) {
  model::Model m = OneBox(0.06, 0.02, {0, -0.03});  // o1: what was seen of the low box
  m.nodes[2].volume = 0.06 * 0.02 * 0.04;
  m.nodes[2].bbox_min = {-0.03, -0.04, 0};
  m.nodes[2].bbox_max = {0.03, -0.02, 0.04};
  m.arcs.push_back(model::Arc::Free("o1"));
  model::Node tall = m.nodes[2];
  tall.id = "o2";
  tall.footprint = {{-0.03, -0.02}, {0.03, -0.02}, {0.03, 0.04}, {-0.03, 0.04}};
  tall.bbox_min = {-0.03, -0.02, 0};
  tall.bbox_max = {0.03, 0.04, 0.06};
  tall.top_height = 0.06;
  tall.centroid = {0, 0.01, 0.03};
  tall.volume = 0.06 * 0.06 * 0.06;
  tall.mass = 0.2;
  m.nodes.push_back(tall);
  model::Arc on_floor = model::Arc::Support(model::kFloorId, "o2");
  on_floor.contact_height = 0.0;
  on_floor.constraint.type = ConstraintType::kFree;
  on_floor.constraint.confidence = 0.9;
  on_floor.pushes.emplace_back();
  m.arcs.push_back(on_floor);
  m.arcs.push_back(model::Arc::Adjacent("o1", "o2"));
  m.arcs.push_back(model::Arc::Free("o2"));
  // A third box on the floor, flush against the tall one's far side.
  model::Node far = tall;
  far.id = "o3";
  for (auto& p : far.footprint) p.y() += 0.06;
  far.bbox_min.y() += 0.06;
  far.bbox_max.y() += 0.06;
  far.centroid.y() += 0.06;
  m.nodes.push_back(far);
  m.arcs.push_back(model::Arc::Support(model::kFloorId, "o3"));
  m.arcs.push_back(model::Arc::Adjacent("o2", "o3"));
  m.arcs.push_back(model::Arc::Free("o3"));
  EXPECT_NO_THROW(model::ValidateModel(m, "before"));

  EXPECT_FALSE(StandOn(&m, "o1", "o2").ok());  // the tall box's top is above the low one's
  EXPECT_FALSE(StandOn(&m, "o2", "o9").ok());
  EXPECT_FALSE(StandOn(&m, "o2", "o2").ok());
  const auto stood = StandOn(&m, "o2", "o1");
  ASSERT_TRUE(stood.ok()) << stood.error;
  EXPECT_FALSE(StandOn(&m, "o2", "o1").ok());  // it no longer stands on the floor

  const model::Node* low = m.FindNode("o1");
  const model::Node* top = m.FindNode("o2");
  ASSERT_TRUE(low && top);
  // The tall box keeps what is above the low box's top.
  EXPECT_NEAR(top->bbox_min.z(), 0.04, 1e-12);
  EXPECT_NEAR(top->centroid.z(), 0.05, 1e-12);
  EXPECT_NEAR(top->volume, 0.06 * 0.06 * 0.02, 1e-12);
  EXPECT_FALSE(top->mass.has_value());  // it was weighed against the floor
  // The low box did not reach under the tall one's centroid: it reaches
  // under all of it now, solid, from the floor to its top.
  EXPECT_TRUE(PolygonContains(low->footprint, {0, 0.01}));
  EXPECT_NEAR(std::abs(SignedArea(low->footprint)), 0.06 * 0.08, 1e-12);
  EXPECT_NEAR(low->centroid.y(), 0.0, 1e-12);
  EXPECT_NEAR(low->centroid.z(), 0.02, 1e-12);
  EXPECT_NEAR(low->volume, 0.06 * 0.08 * 0.04, 1e-12);
  EXPECT_NEAR(low->bbox_max.y(), 0.04, 1e-12);
  EXPECT_EQ(m.SupportOf("o1")->contact_polygon, low->footprint);

  const model::Arc* arc = m.SupportOf("o2");
  ASSERT_TRUE(arc);
  EXPECT_EQ(arc->parent, "o1");
  EXPECT_EQ(arc->constraint.type, ConstraintType::kUnknown);  // pushed against the floor
  EXPECT_TRUE(arc->pushes.empty());
  EXPECT_NEAR(arc->contact_height.value_or(0), 0.04, 1e-12);
  ASSERT_TRUE(arc->free_space);
  EXPECT_EQ(*arc->free_space, low->footprint);
  // Neither the low box nor the third one, on the floor, stands beside it now
  // (random-1624: the model kept such a neighbour and broke its rules).
  for (const auto& a : m.arcs) {
    EXPECT_FALSE(a.kind == model::ArcKind::kAdjacent) << a.a << " and " << a.b;
    EXPECT_FALSE(a.kind == model::ArcKind::kFree && a.child == "o1") << "o1 carries now";
  }
  EXPECT_NO_THROW(model::ValidateModel(m, "stand on"));
}

// random-99: the scan gave a box's lower 17 mm to the slab it stood flush
// against (one footprint for both) and stood the box's upper part on it.
TEST(ModelUpdateTest, ABoxWhoseLowerPartTheSlabTookTakesItBackAndStandsBesideIt) {
  model::Model m = OneBox(0.11, 0.09, {-0.005, 0});  // o1: the slab and the box's lower part
  m.nodes[2].top_height = 0.017;
  m.nodes[2].bbox_min = {-0.06, -0.045, 0};
  m.nodes[2].bbox_max = {0.05, 0.045, 0.017};
  m.nodes[2].volume = 0.11 * 0.09 * 0.017;
  model::Node box = m.nodes[2];
  box.id = "o2";
  box.footprint = {{0.014, -0.045}, {0.05, -0.045}, {0.05, 0.045}, {0.014, 0.045}};
  box.bbox_min = {0.014, -0.045, 0.017};
  box.bbox_max = {0.05, 0.045, 0.032};
  box.top_height = 0.032;
  box.centroid = {0.032, 0, 0.0245};
  box.volume = 0.036 * 0.09 * 0.015;
  m.nodes.push_back(box);
  model::Arc on = model::Arc::Support("o1", "o2");
  on.contact_height = 0.017;
  on.pushes.emplace_back();
  m.arcs.push_back(on);
  m.arcs.push_back(model::Arc::Free("o2"));
  const Polygon2 was = box.footprint;

  EXPECT_FALSE(TakeLowerPart(&m, "o1", was).ok());  // the slab stands on the floor
  EXPECT_FALSE(TakeLowerPart(&m, "o9", was).ok());
  const auto took = TakeLowerPart(&m, "o2", was);
  ASSERT_TRUE(took.ok()) << took.error;
  const model::Node* slab = m.FindNode("o1");
  const model::Node* top = m.FindNode("o2");
  ASSERT_TRUE(slab && top);
  EXPECT_NEAR(top->bbox_min.z(), 0.0, 1e-12);
  EXPECT_NEAR(top->centroid.z(), 0.016, 1e-12);
  EXPECT_NEAR(top->volume, 0.036 * 0.09 * 0.032, 1e-12);
  // The slab keeps what lies on its side of the box.
  EXPECT_NEAR(slab->bbox_max.x(), 0.014, 1e-12);
  EXPECT_NEAR(std::abs(SignedArea(slab->footprint)), 0.074 * 0.09, 1e-12);
  EXPECT_NEAR(slab->centroid.x(), -0.023, 1e-12);
  EXPECT_NEAR(slab->volume, 0.074 * 0.09 * 0.017, 1e-12);
  const model::Arc* arc = m.SupportOf("o2");
  ASSERT_TRUE(arc);
  EXPECT_EQ(arc->parent, model::kFloorId);
  EXPECT_NEAR(arc->contact_height.value_or(1), 0.0, 1e-12);
  EXPECT_TRUE(arc->pushes.empty());  // they were against the slab
  bool beside = false, slab_free = false;
  for (const auto& a : m.arcs) {
    beside = beside || (a.kind == model::ArcKind::kAdjacent && a.a == "o1" && a.b == "o2");
    slab_free = slab_free || (a.kind == model::ArcKind::kFree && a.child == "o1");
  }
  EXPECT_TRUE(beside);
  EXPECT_TRUE(slab_free) << "the slab carries nothing now";
  EXPECT_NO_THROW(model::ValidateModel(m, "take lower part"));
  EXPECT_FALSE(TakeLowerPart(&m, "o2", was).ok());  // it stands on the floor now
}

TEST(ModelUpdateTest, LeftBehindOptionsOutOfRangeAreRefusedByName) {
  std::string why;
  EXPECT_TRUE(LeftBehindOptions{}.IsValid(&why)) << why;
  auto refused = [&](LeftBehindOptions o, const std::string& name) {
    EXPECT_FALSE(o.IsValid(&why)) << name;
    EXPECT_NE(why.find(name), std::string::npos) << why;
  };
  for (const double bad : {-0.1, std::nan("")}) {
    LeftBehindOptions o;
    o.clear_m = bad;
    refused(o, "margins");
    o = {};
    o.part_min_m = bad;
    refused(o, "part_min_m");
    o = {};
    o.spread_m = bad;
    refused(o, "spread_m");
  }
  for (const double bad : {0.0, 1.5, std::nan("")}) {
    LeftBehindOptions o;
    o.min_share = bad;
    refused(o, "min_share");
  }
  LeftBehindOptions o;
  o.min_returns = 0;
  refused(o, "min_returns");
}

TEST(ModelUpdateTest, FindSecondMotionSeparatesTwoBodiesAndNotNoise) {
  std::mt19937_64 rng(9);
  const motion::Points2 before = {{-0.05, 0.02}, {-0.05, -0.02}, {-0.01, 0.02}, {-0.01, -0.02},
                                  {0.01, 0.02},  {0.01, -0.02},  {0.05, 0.02},  {0.05, -0.02}};
  const model::Motion2 pushed = AboutPoint(0.2, {-0.06, 0.03}, {0.01, 0});
  model::Motion2 follow;
  follow.t = {0.004, 0.001};
  motion::Points2 after;
  for (std::size_t i = 0; i < before.size(); ++i)
    after.push_back(motion::Apply(before[i].x() < 0 ? pushed : follow, before[i]));
  SecondMotionOptions so;
  so.sigma_m = kSigma;
  const auto groups = FindSecondMotion(before, after, so);
  ASSERT_TRUE(groups);
  EXPECT_EQ(groups->size(), 4u);
  motion::Points2 one;
  for (const auto& p : before) one.push_back(motion::Apply(pushed, p));
  EXPECT_FALSE(FindSecondMotion(before, one, so));
}

TEST(ModelUpdateTest, FindSecondMotionAllowsForMarksThatWentFarAndWantsADistinctMotion) {
  // Four still marks of one body and three of a neighbour pushed 40 mm,
  // one of them 0.25 mm off its body's rigid motion, as a mark that moved
  // that far is at 3x noise: still two bodies, because the error of a mark
  // grows with how far it went.
  const motion::Points2 still = {{-0.06, 0.02}, {-0.06, -0.02}, {-0.02, 0.02}, {-0.02, -0.02}};
  const motion::Points2 pushed = {{0.02, 0.02}, {0.02, -0.02}, {0.05, 0.0}};
  const model::Motion2 slide = AboutPoint(0.3, {0.035, 0.0}, {0.0, 0.04});
  motion::Points2 before = still, after = still;
  for (const auto& p : pushed) {
    before.push_back(p);
    after.push_back(motion::Apply(slide, p));
  }
  after.back() += Eigen::Vector2d(0.00025, 0.0);
  SecondMotionOptions so;
  so.sigma_m = kSigma;
  const auto groups = FindSecondMotion(before, after, so);
  ASSERT_TRUE(groups);
  EXPECT_EQ(groups->size(), 4u);
  SecondMotionOptions exact = so;
  exact.relative_error = 0;
  EXPECT_FALSE(FindSecondMotion(before, after, exact)) << "a 4 sigma gate of still marks";

  // One body pushed 40 mm whose two marks came out 0.6 mm off the other
  // two (random-87 at 3x: 0.4 mm): not two bodies, which part by millimetres.
  const motion::Points2 box = {{-0.02, 0.01}, {-0.02, -0.01}, {0.02, 0.01}, {0.02, -0.01}};
  motion::Points2 moved;
  for (std::size_t i = 0; i < box.size(); ++i)
    moved.push_back(motion::Apply(slide, box[i]) +
                    (i < 2 ? Eigen::Vector2d(0.0006, 0.0) : Eigen::Vector2d::Zero()));
  EXPECT_FALSE(FindSecondMotion(box, moved, so));
  SecondMotionOptions loose = so;
  loose.distinct_m = 0.0002;
  EXPECT_TRUE(FindSecondMotion(box, moved, loose)) << "without the distinct-motion floor";
}

TEST(ModelUpdateTest, MoveNodeMovesEverythingItsMotionMoves) {
  model::Model m = OneBox(0.1, 0.06, {0.05, 0});
  model::Node& n = m.nodes[2];
  n.markers = {{0.07, 0.01, 0.04}};
  const model::Motion2 quarter = AboutPoint(M_PI / 2, {0, 0});
  MoveNode(&n, quarter);
  EXPECT_NEAR(n.centroid.x(), 0.0, 1e-12);
  EXPECT_NEAR(n.centroid.y(), 0.05, 1e-12);
  EXPECT_NEAR(n.markers[0].x(), -0.01, 1e-12);
  EXPECT_NEAR(n.bbox_max.y(), 0.1, 1e-12);
  EXPECT_NEAR(n.bbox_min.x(), -0.03, 1e-12);
}

}  // namespace
}  // namespace hv::learn
