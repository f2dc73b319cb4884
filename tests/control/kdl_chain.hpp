#pragma once
// Builds the OROCOS KDL chain equivalent of a ChainDescription (the independent oracle): one
// Segment(Joint(RotZ|TransZ), Frame::DH(a, alpha, d, theta_offset)) per joint, plus fixed base
// and tool segments.
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include "teleop/control/chain_description.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control::test {

/// Isometry3 -> KDL::Frame.
inline KDL::Frame to_kdl(const Isometry3& t) {
  const Matrix3 r = t.linear();
  return {KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1),
                        r(2, 2)),
          KDL::Vector(t.translation().x(), t.translation().y(), t.translation().z())};
}

/// KDL::Frame -> Isometry3.
inline Isometry3 from_kdl(const KDL::Frame& f) {
  Isometry3 t = Isometry3::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      t.linear()(r, c) = f.M(static_cast<unsigned>(r), static_cast<unsigned>(c));
    }
    t.translation()[r] = f.p[static_cast<unsigned>(r)];
  }
  return t;
}

/// The KDL chain of `d`.
inline KDL::Chain make_kdl_chain(const ChainDescription& d) {
  KDL::Chain chain;
  chain.addSegment(KDL::Segment("base", KDL::Joint(KDL::Joint::Fixed), to_kdl(d.base)));
  for (const DhJoint& j : d.joints) {
    const KDL::Joint joint(j.type == JointType::kRevolute ? KDL::Joint::RotZ : KDL::Joint::TransZ);
    chain.addSegment(
        KDL::Segment(joint, KDL::Frame::DH(j.a_m, j.alpha_rad, j.d_m, j.theta_offset_rad)));
  }
  chain.addSegment(KDL::Segment("tool", KDL::Joint(KDL::Joint::Fixed), to_kdl(d.tool)));
  return chain;
}

/// JointVector -> KDL::JntArray.
inline KDL::JntArray to_kdl(const JointVector& q) {
  KDL::JntArray a(kSlaveJoints);
  for (int i = 0; i < kSlaveJoints; ++i) {
    a(static_cast<unsigned>(i)) = q[i];
  }
  return a;
}

}  // namespace teleop::control::test
