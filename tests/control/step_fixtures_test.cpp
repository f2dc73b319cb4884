// Stage 4 of TeleopController::step(), the fixtures (control/src/teleop_controller_fixtures.hpp):
// the shortcuts are FixtureSet::shape() / admissible() bit for bit (points inside and outside the
// workspace box, with and without fixtures), the capture offset decays linearly at the capture
// speed to exactly zero, and the shaped references of a step against their closed forms.
#include <gtest/gtest.h>

#include <alloc_counter.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "teleop_controller_fixtures.hpp"

namespace teleop::control {
namespace {

const Vector3 kLo(-0.5, -0.5, 0.0);
const Vector3 kHi(0.5, 0.5, 1.0);

bool same_bits(const Vector3& a, const Vector3& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

FixtureConfig axis_and_regions() {
  FixtureConfig c;
  c.axis.mode = AxisMode::kGuide;
  c.axis.entry_m = Vector3(0.1, 0.0, 0.5);
  c.axis.target_m = Vector3(0.1, 0.0, 0.3);
  c.region_count = 2;
  c.regions[0] = {RegionShape::kSphere, Vector3(0.3, 0.2, 0.5), Vector3::Zero(), 0.05, false};
  c.regions[1] = {RegionShape::kHalfSpace, Vector3(0.0, 0.0, 0.2), Vector3(0.0, 0.0, -1.0), 0.0,
                  false};
  return c;
}

TEST(StepFixtures, ShortcutsAreTheFixtureSetBitForBit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.8, 1.3);  // inside and outside the box
  FixtureSet none(kLo, kHi);
  FixtureSet some(kLo, kHi);
  ASSERT_TRUE(some.configure(axis_and_regions()));
  int inside = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vector3 x(u(rng), u(rng), u(rng));
    const Vector3 from(0.6 * u(rng), 0.6 * u(rng), 0.5 + 0.3 * u(rng));
    inside += detail::in_box(x, kLo, kHi) ? 1 : 0;
    for (const FixtureSet* f : {&none, &some}) {
      EXPECT_TRUE(same_bits(detail::shape_fast(*f, kLo, kHi, x), f->shape(x)));
      EXPECT_EQ(detail::admissible_fast(*f, kLo, kHi, from, x), f->admissible(from, x));
    }
  }
  EXPECT_GT(inside, 2000);  // both branches taken
  EXPECT_LT(inside, 18000);
  // On the faces, signed zeros and a NaN: still FixtureSet's answer.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Vector3& x : {kLo, kHi, Vector3(-0.0, 0.5, 0.0), Vector3(nan, 0.0, 0.5)}) {
    EXPECT_TRUE(same_bits(detail::shape_fast(none, kLo, kHi, x), none.shape(x)));
    EXPECT_EQ(detail::admissible_fast(none, kLo, kHi, Vector3(0.0, 0.0, 0.5), x),
              none.admissible(Vector3(0.0, 0.0, 0.5), x));
  }
  // Without fixtures the shape is the box clamp.
  const Vector3 out(0.7, -0.2, -0.1);
  EXPECT_EQ(detail::shape_fast(none, kLo, kHi, out), Vector3(0.5, -0.2, 0.0));
}

TEST(StepFixtures, CaptureOffsetShrinksByTheCaptureStepToExactlyZero) {
  // 3 mm at 5 mm/s and 1 ms: 5 um per step, zero after 600 steps, and it stays zero.
  const Vector3 start(1.8e-3, -2.4e-3, 0.0);  // |start| = 3 mm
  Vector3 o = start;
  const double step = 0.005 * 0.001;
  for (int k = 1; k <= 599; ++k) {
    detail::decay_capture_offset(o, step);
    EXPECT_NEAR(o.norm(), 3e-3 - k * step, 1e-15) << k;
    EXPECT_LT((o.normalized() - start.normalized()).norm(), 1e-12);  // the direction is kept
  }
  detail::decay_capture_offset(o, step);  // at most a rounding residue left: the next zeroes it
  detail::decay_capture_offset(o, step);
  EXPECT_EQ(o, Vector3::Zero());
  Vector3 signed_zero(-0.0, 0.0, -0.0);
  detail::decay_capture_offset(signed_zero, step);
  EXPECT_TRUE(same_bits(signed_zero, Vector3(-0.0, 0.0, -0.0)));
}

TEST(StepFixtures, ShapedReferencesWithoutFixturesAreTheReferencesPlusTheOffset) {
  FixtureSet none(kLo, kHi);
  detail::ReferencePoints r;
  r.prev = Vector3(0.1, 0.2, 0.3);
  r.now = Vector3(0.1002, 0.2, 0.3001);
  Vector3 offset(0.0, 3e-3, -4e-3);  // 5 mm
  const double step = 1e-3;          // 1 mm per step
  const detail::ShapedReference s =
      detail::shape_references(none, kLo, kHi, r, nullptr, step, offset);
  EXPECT_EQ(s.prev, r.prev + Vector3(0.0, 3e-3, -4e-3));  // the offset of the period's start
  EXPECT_EQ(s.pd, s.prev);                                // commanded feedback: r_pd = r_prev
  EXPECT_TRUE(same_bits(s.now_raw, r.now));
  EXPECT_FALSE(s.limited);
  EXPECT_LT((offset - Vector3(0.0, 2.4e-3, -3.2e-3)).norm(), 1e-15);  // 4 mm left
  EXPECT_EQ(s.now, r.now + offset);
  // Measured feedback: r_pd is its own point.
  r.pd_is_prev = false;
  r.pd = Vector3(0.11, 0.2, 0.3);
  const detail::ShapedReference m =
      detail::shape_references(none, kLo, kHi, r, nullptr, step, offset);
  EXPECT_LT((m.pd - (r.pd + Vector3(0.0, 2.4e-3, -3.2e-3))).norm(), 1e-15);
}

TEST(StepFixtures, AnchorOffAConstrainAxisHoldsAndIsBroughtOntoIt) {
  FixtureConfig c;
  c.axis.mode = AxisMode::kConstrain;
  c.axis.entry_m = Vector3(0.1, 0.0, 0.5);
  c.axis.target_m = Vector3(0.1, 0.0, 0.3);
  FixtureSet f(kLo, kHi);
  ASSERT_TRUE(f.configure(c));
  const Vector3 tip(0.104, 0.003, 0.45);  // 5 mm off the line x = 0.1, y = 0
  detail::ReferencePoints r;
  r.prev = tip;  // the anchoring step: the reference is the tip
  r.now = tip;
  Vector3 offset = Vector3::Zero();
  const double step = 0.005 * 0.001;
  const detail::ShapedReference s = detail::shape_references(f, kLo, kHi, r, &tip, step, offset);
  // The offset is the tip's distance from the line, so the anchoring step's reference is the tip.
  EXPECT_LT((s.prev - tip).norm(), 1e-16);
  EXPECT_LT((s.now_raw - Vector3(0.1, 0.0, 0.45)).norm(), 1e-16);  // the projection on the line
  EXPECT_TRUE(s.limited);
  EXPECT_NEAR(offset.norm(), 5e-3 - step, 1e-15);  // then decays at the capture speed
  EXPECT_LT((s.now - (Vector3(0.1, 0.0, 0.45) + offset)).norm(), 1e-16);
}

TEST(StepFixtures, NothingAllocates) {
  FixtureSet f(kLo, kHi);
  ASSERT_TRUE(f.configure(axis_and_regions()));
  detail::ReferencePoints r;
  r.prev = Vector3(0.1, 0.0, 0.45);
  r.now = Vector3(0.1, 0.01, 0.44);
  Vector3 offset(1e-3, 0.0, 0.0);
  const teleop::test::AllocationScope scope;
  double sink = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const detail::ShapedReference s =
        detail::shape_references(f, kLo, kHi, r, nullptr, 1e-6, offset);
    sink += s.now.x() + (detail::admissible_fast(f, kLo, kHi, r.prev, s.now) ? 1.0 : 0.0);
  }
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_GT(sink, 0.0);
}

}  // namespace
}  // namespace teleop::control
