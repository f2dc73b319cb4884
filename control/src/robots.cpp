// The shipped robot models (keep identical to config/robots/*.yaml).
#include "teleop/control/robots.hpp"

#include <numbers>

namespace teleop::control::robots {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

DhJoint revolute(double a_m, double alpha_rad, double d_m, double theta_offset_rad, double min_deg,
                 double max_deg, double max_velocity) {
  DhJoint j;
  j.type = JointType::kRevolute;
  j.a_m = a_m;
  j.alpha_rad = alpha_rad;
  j.d_m = d_m;
  j.theta_offset_rad = theta_offset_rad;
  j.min = min_deg * kDeg;
  j.max = max_deg * kDeg;
  j.max_velocity = max_velocity;
  return j;
}

}  // namespace

ChainDescription puma560_like() {
  ChainDescription c;
  c.name = "puma560_like";
  c.convention = "standard_dh";
  // Corke's standard-DH PUMA 560: a2 = 0.4318, a3 = 0.0203, d3 = 0.15005, d4 = 0.4318.
  c.joints = {
      revolute(0.0, kPi / 2, 0.0, 0.0, -160.0, 160.0, 2.0),
      revolute(0.4318, 0.0, 0.0, 0.0, -225.0, 45.0, 2.0),
      revolute(0.0203, -kPi / 2, 0.15005, 0.0, -45.0, 225.0, 2.5),
      revolute(0.0, kPi / 2, 0.4318, 0.0, -110.0, 170.0, 4.0),
      revolute(0.0, -kPi / 2, 0.0, 0.0, -100.0, 100.0, 4.0),
      revolute(0.0, 0.0, 0.0, 0.0, -266.0, 266.0, 5.0),
  };
  c.base = Isometry3::Identity();
  c.base.translation() = Vector3(0.0, 0.0, 0.6718);  // pedestal height [m]
  c.tool = Isometry3::Identity();
  c.tool.translation() = Vector3(0.0, 0.0, 0.10);  // instrument along z6 [m]
  return c;
}

ChainDescription puncture_arm() {
  ChainDescription c;
  c.name = "puncture_arm";
  c.convention = "standard_dh";
  DhJoint insertion;
  insertion.type = JointType::kPrismatic;
  insertion.a_m = 0.0;
  insertion.alpha_rad = 0.0;
  insertion.d_m = 0.10;
  insertion.theta_offset_rad = 0.0;
  insertion.min = 0.0;
  insertion.max = 0.12;
  insertion.max_velocity = 0.05;
  c.joints = {
      revolute(0.0, kPi / 2, 0.35, 0.0, -170.0, 170.0, 1.5),   // base yaw
      revolute(0.30, 0.0, 0.0, kPi / 2, -120.0, 120.0, 1.5),   // shoulder
      revolute(0.0, kPi / 2, 0.0, 0.0, -135.0, 135.0, 2.0),    // elbow
      revolute(0.0, -kPi / 2, 0.25, 0.0, -170.0, 170.0, 2.5),  // forearm roll
      revolute(0.0, 0.0, 0.05, 0.0, -180.0, 180.0, 3.0),       // needle roll
      insertion,                                               // needle insertion [m]
  };
  c.base = Isometry3::Identity();
  c.tool = Isometry3::Identity();
  return c;
}

}  // namespace teleop::control::robots
