// step(), reset() and set_scale() perform zero heap allocations (operator new counted), for every
// filter kind, both feedback sources, clutch toggling, limits and invalid inputs.
#include <gtest/gtest.h>

#include <alloc_counter.hpp>
#include <cmath>
#include <limits>

#include "closed_loop.hpp"

namespace teleop::control {
namespace {

TEST(Allocation, StepNeverAllocates) {
  const FilterKind kinds[] = {FilterKind::kNone, FilterKind::kMovingAverage,
                              FilterKind::kButterworth, FilterKind::kOneEuro};
  for (const FilterKind kind : kinds) {
    for (const FeedbackSource feedback : {FeedbackSource::kCommanded, FeedbackSource::kMeasured}) {
      TeleopControllerConfig c;
      c.filters.master.type = kind;
      c.filters.slave.type = kind;
      c.slave.feedback = feedback;
      c.master_velocity_source = MasterVelocitySource::kMasterJacobian;
      TeleopController controller(robots::puma560_like(), c);  // may allocate
      JointVector q = test::puma_nominal();
      const teleop::test::AllocationScope scope;
      controller.reset(q);
      std::uint64_t cycles = 0;
      for (int s = 0; s < 5000; ++s) {
        const double t = s * 0.001;
        StepInput in;
        in.master_position = Vector3(0.03 * std::sin(6.0 * t), 0.02 * std::cos(3.0 * t), 0.0);
        in.master_orientation = Quaternion(Eigen::AngleAxisd(0.3 * std::sin(t), Vector3::UnitZ()));
        in.has_master_velocity = (s % 2) == 0;
        in.master_velocity = Vector3(0.18 * std::cos(6.0 * t), 0.0, 0.0);
        in.engaged = (s / 700) % 3 != 2;
        in.measured_joints = q;
        in.dt_s = 0.001;
        if (s % 997 == 0) {
          in.master_position.x() = std::numeric_limits<double>::quiet_NaN();
        }
        if (s == 2500) {
          controller.set_scale(Vector3(0.5, 1.0, 2.0));
        }
        if (s == 4000) {
          in.master_position.x() = 1.0;  // a jump: velocity limits engage
        }
        const StepOutput out = controller.step(in);
        q = out.joint_command;
        ++cycles;
      }
      EXPECT_EQ(scope.allocations(), 0U) << "filter kind " << static_cast<int>(kind);
      EXPECT_EQ(cycles, 5000U);
    }
  }
}

TEST(Allocation, CounterSeesAllocations) {
  // The counter is live: a heap allocation is counted (so the zero above means something).
  const teleop::test::AllocationScope scope;
  auto* p = new double(1.0);
  EXPECT_GE(scope.allocations(), 1U);
  delete p;
}

}  // namespace
}  // namespace teleop::control
