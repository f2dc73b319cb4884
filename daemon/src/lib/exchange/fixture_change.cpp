// Plain-data fixture changes to the control library's fixtures (fixture_change.hpp).
#include "teleop/daemon/exchange/fixture_change.hpp"

namespace teleop::daemon {
namespace {

teleop::Vector3 to_vector(const std::array<double, 3>& v) noexcept {
  return {v[0], v[1], v[2]};
}

}  // namespace

control::InsertionAxis to_axis(const AxisSpec& spec, const control::InsertionAxis& base) noexcept {
  control::InsertionAxis out = base;  // capture_speed_m_s, align_rate_rad_s
  out.mode = spec.mode;
  out.entry_m = to_vector(spec.entry_m);
  out.target_m = to_vector(spec.target_m);
  out.guide_factor = spec.guide_factor;
  out.depth_stop = spec.depth_stop;
  out.depth_margin_m = spec.depth_margin_m;
  out.align_tool = spec.align_tool;
  return out;
}

control::FixtureRegion to_region(const RegionSpec& spec) noexcept {
  control::FixtureRegion out;
  out.shape = spec.shape;
  out.a = to_vector(spec.a);
  out.b = to_vector(spec.b);
  out.radius_m = spec.radius_m;
  out.keep_in = false;
  return out;
}

}  // namespace teleop::daemon
