// Virtual fixtures: validation, the reference shaping and the hard check (fixtures.hpp,
// docs/fixtures.md).
#include "teleop/control/fixtures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "teleop/core/number_text.hpp"

namespace teleop::control {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
/// The largest capture speed [m/s] and alignment rate [rad/s] accepted.
constexpr double kMaxCaptureSpeedMS = 0.05;
constexpr double kMaxAlignRateRadS = 5.0;
/// Largest sphere radius [m] and the largest tolerance [m].
constexpr double kMaxRadiusM = 2.0;
constexpr double kMaxToleranceM = 1e-4;

std::string vector_text(const Vector3& v) {
  return "[" + format_number(v.x()) + ", " + format_number(v.y()) + ", " + format_number(v.z()) +
         "]";
}

bool inside_box(const Vector3& p, const Vector3& lo, const Vector3& hi) noexcept {
  return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
}

std::string region_field(std::size_t i, const char* key) {
  return "regions[" + std::to_string(i) + "]." + key;
}

void check_point(std::vector<FieldIssue>& out, const std::string& field, const Vector3& p,
                 const Vector3& lo, const Vector3& hi) {
  if (!p.allFinite()) {
    out.push_back(
        {field, "'" + vector_text(p) + "' is not allowed; allowed: three finite numbers"});
  } else if (!inside_box(p, lo, hi)) {
    out.push_back({field, "'" + vector_text(p) + "' is outside the workspace box " +
                              vector_text(lo) + " .. " + vector_text(hi) +
                              "; allowed: a point inside it (slave.workspace)"});
  }
}

void check_range(std::vector<FieldIssue>& out, const std::string& field, double v, double lo,
                 double hi, bool open_low, const std::string& allowed) {
  const bool ok = std::isfinite(v) && (open_low ? v > lo : v >= lo) && v <= hi;
  if (!ok) {
    out.push_back({field, "'" + format_number(v) + "' is not allowed; allowed: " + allowed});
  }
}

void axis_issues(const InsertionAxis& a, const Vector3& lo, const Vector3& hi,
                 std::vector<FieldIssue>& out) {
  check_range(out, "axis.guide_factor", a.guide_factor, 0.0, 1.0, false, "0..1");
  check_range(out, "axis.capture_speed_m_s", a.capture_speed_m_s, 0.0, kMaxCaptureSpeedMS, true,
              "> 0, <= " + format_number(kMaxCaptureSpeedMS));
  check_range(out, "axis.align_rate_rad_s", a.align_rate_rad_s, 0.0, kMaxAlignRateRadS, true,
              "> 0, <= " + format_number(kMaxAlignRateRadS));
  if (a.mode == AxisMode::kOff) {
    return;
  }
  const std::size_t before = out.size();
  check_point(out, "axis.entry_m", a.entry_m, lo, hi);
  check_point(out, "axis.target_m", a.target_m, lo, hi);
  if (out.size() != before) {
    return;
  }
  const double length = (a.target_m - a.entry_m).norm();
  if (!(length >= kMinAxisLengthM)) {
    out.push_back({"axis.target_m", "'" + vector_text(a.target_m) + "' lies " +
                                        format_number(length) + " m from the entry point " +
                                        vector_text(a.entry_m) + "; allowed: at least " +
                                        format_number(kMinAxisLengthM) + " m from it"});
    return;
  }
  check_range(out, "axis.depth_margin_m", a.depth_margin_m, 0.0, length, false,
              "0..the axis length " + format_number(length));
}

void region_issues(std::size_t i, const FixtureRegion& r, const Vector3& lo, const Vector3& hi,
                   std::vector<FieldIssue>& out) {
  switch (r.shape) {
    case RegionShape::kSphere:
      check_point(out, region_field(i, "centre_m"), r.a, lo, hi);
      check_range(out, region_field(i, "radius_m"), r.radius_m, 0.0, kMaxRadiusM, true,
                  "> 0, <= " + format_number(kMaxRadiusM));
      break;
    case RegionShape::kBox:
      if (!r.a.allFinite()) {
        out.push_back({region_field(i, "min_m"),
                       "'" + vector_text(r.a) + "' is not allowed; allowed: three finite numbers"});
      } else if (!r.b.allFinite()) {
        out.push_back({region_field(i, "max_m"),
                       "'" + vector_text(r.b) + "' is not allowed; allowed: three finite numbers"});
      } else if (!(r.a.array() < r.b.array()).all()) {
        out.push_back({region_field(i, "max_m"),
                       "'" + vector_text(r.b) + "' is not above min_m " + vector_text(r.a) +
                           " on every axis; allowed: max_m > min_m per axis"});
      } else if (!(r.a.array() < hi.array()).all() || !(r.b.array() > lo.array()).all()) {
        out.push_back({region_field(i, "min_m"), "the box " + vector_text(r.a) + " .. " +
                                                     vector_text(r.b) +
                                                     " does not overlap the workspace box; "
                                                     "allowed: a box that overlaps it"});
      }
      break;
    case RegionShape::kHalfSpace:
      check_point(out, region_field(i, "point_m"), r.a, lo, hi);
      if (!r.b.allFinite() || !(r.b.norm() > 1e-9)) {
        out.push_back({region_field(i, "normal"), "'" + vector_text(r.b) +
                                                      "' is not allowed; allowed: a finite, "
                                                      "non-zero direction"});
      }
      break;
  }
}

}  // namespace

std::vector<FieldIssue> validate(const FixtureConfig& config, const Vector3& workspace_min,
                                 const Vector3& workspace_max) {
  std::vector<FieldIssue> out;
  axis_issues(config.axis, workspace_min, workspace_max, out);
  if (config.region_count < 0 || config.region_count > kMaxFixtureRegions) {
    out.push_back({"regions", std::to_string(config.region_count) +
                                  " regions are not allowed; allowed: at most " +
                                  std::to_string(kMaxFixtureRegions)});
  } else {
    for (int i = 0; i < config.region_count; ++i) {
      region_issues(static_cast<std::size_t>(i), config.regions[static_cast<std::size_t>(i)],
                    workspace_min, workspace_max, out);
    }
  }
  check_range(out, "tolerance_m", config.tolerance_m, 0.0, kMaxToleranceM, false,
              "0.." + format_number(kMaxToleranceM));
  return out;
}

FixtureSet::FixtureSet(const Vector3& workspace_min, const Vector3& workspace_max) noexcept
    : workspace_min_(workspace_min), workspace_max_(workspace_max) {
  workspace_.shape = RegionShape::kBox;
  workspace_.a = workspace_min;
  workspace_.b = workspace_max;
  workspace_.keep_in = true;
}

bool FixtureSet::configure(const FixtureConfig& config) noexcept {
  try {
    if (!validate(config, workspace_min_, workspace_max_).empty()) {
      return false;
    }
  } catch (...) {  // validate() builds messages (allocates); out of memory: refuse
    return false;
  }
  return adopt(config);
}

namespace {
bool computable(const FixtureRegion& r) noexcept {
  if (!r.a.allFinite() || !r.b.allFinite() || !std::isfinite(r.radius_m)) {
    return false;
  }
  switch (r.shape) {
    case RegionShape::kSphere:
      return r.radius_m > 0.0;
    case RegionShape::kBox:
      return (r.a.array() < r.b.array()).all();
    case RegionShape::kHalfSpace:
      return r.b.norm() > 1e-9;
  }
  return false;
}
}  // namespace

bool FixtureSet::adopt(const FixtureConfig& config) noexcept {
  const InsertionAxis& a = config.axis;
  if (config.region_count < 0 || config.region_count > kMaxFixtureRegions ||
      !std::isfinite(config.tolerance_m) || !(config.tolerance_m >= 0.0)) {
    return false;
  }
  if (a.mode != AxisMode::kOff) {
    const double length = (a.target_m - a.entry_m).norm();
    if (!a.entry_m.allFinite() || !a.target_m.allFinite() || !(length >= kMinAxisLengthM) ||
        !(a.depth_margin_m >= 0.0 && a.depth_margin_m <= length) ||
        !(a.guide_factor >= 0.0 && a.guide_factor <= 1.0)) {
      return false;
    }
  }
  if (!(a.capture_speed_m_s > 0.0) || !(a.align_rate_rad_s > 0.0) ||
      !std::isfinite(a.capture_speed_m_s) || !std::isfinite(a.align_rate_rad_s)) {
    return false;
  }
  for (int i = 0; i < config.region_count; ++i) {
    if (!computable(config.regions[static_cast<std::size_t>(i)])) {
      return false;
    }
  }
  config_ = config;
  for (int i = 0; i < config_.region_count; ++i) {
    FixtureRegion& r = config_.regions[static_cast<std::size_t>(i)];
    if (r.shape == RegionShape::kHalfSpace) {
      r.b.normalize();
    }
  }
  u_.setZero();
  stop_depth_m_ = 0.0;
  if (config_.axis.mode != AxisMode::kOff) {
    const Vector3 d = config_.axis.target_m - config_.axis.entry_m;
    u_ = d.normalized();
    stop_depth_m_ = d.norm() - config_.axis.depth_margin_m;
  }
  line_block_m_ = std::numeric_limits<double>::infinity();
  if (config_.axis.mode == AxisMode::kConstrain) {
    for (int i = 0; i < config_.region_count; ++i) {
      const double entry = line_entry_depth(config_.regions[static_cast<std::size_t>(i)]);
      if (entry >= 0.0) {  // entered ahead of E (behind it, or E inside: not on the path)
        line_block_m_ = std::min(line_block_m_, entry);
      }
    }
  }
  return true;
}

void FixtureSet::clear() noexcept {
  config_ = FixtureConfig{};
  u_.setZero();
  stop_depth_m_ = 0.0;
  line_block_m_ = std::numeric_limits<double>::infinity();
}

double FixtureSet::stop_violation(const Vector3& p) const noexcept {
  if (config_.axis.mode == AxisMode::kOff || !config_.axis.depth_stop) {
    return kNegInf;
  }
  return u_.dot(p - config_.axis.entry_m) - stop_depth_m_;
}

double FixtureSet::region_violation(const FixtureRegion& r, const Vector3& p) noexcept {
  double inside = 0.0;  // > 0: p is inside the shape by this much
  switch (r.shape) {
    case RegionShape::kSphere:
      inside = r.radius_m - (p - r.a).norm();
      break;
    case RegionShape::kBox:
      inside = std::min((p - r.a).minCoeff(), (r.b - p).minCoeff());
      break;
    case RegionShape::kHalfSpace:
      inside = (p - r.a).dot(r.b);  // the normal points into the region
      break;
  }
  return r.keep_in ? -inside : inside;
}

Vector3 FixtureSet::push_out(const FixtureRegion& r, const Vector3& p) noexcept {
  switch (r.shape) {
    case RegionShape::kSphere: {
      const Vector3 d = p - r.a;
      const double n = d.norm();
      const Vector3 dir = n > 0.0 ? Vector3(d / n) : Vector3::UnitZ();
      return r.a + dir * r.radius_m;
    }
    case RegionShape::kBox: {
      if (r.keep_in) {
        return p.cwiseMax(r.a).cwiseMin(r.b);
      }
      // The nearest face of the box.
      Vector3 q = p;
      double best = std::numeric_limits<double>::infinity();
      int axis = 0;
      bool upper = false;
      for (int i = 0; i < 3; ++i) {
        if (p[i] - r.a[i] < best) {
          best = p[i] - r.a[i];
          axis = i;
          upper = false;
        }
        if (r.b[i] - p[i] < best) {
          best = r.b[i] - p[i];
          axis = i;
          upper = true;
        }
      }
      q[axis] = upper ? r.b[axis] : r.a[axis];
      return q;
    }
    case RegionShape::kHalfSpace:  // called on a violating point: onto the plane
      return p - (p - r.a).dot(r.b) * r.b;
  }
  return p;
}

double FixtureSet::line_entry_depth(const FixtureRegion& r) const noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Vector3& e = config_.axis.entry_m;
  switch (r.shape) {
    case RegionShape::kSphere: {
      const Vector3 c = r.a - e;
      const double along = c.dot(u_);
      const double h2 = r.radius_m * r.radius_m - (c - along * u_).squaredNorm();
      return h2 > 0.0 ? along - std::sqrt(h2) : kInf;
    }
    case RegionShape::kBox: {  // slab method
      double t_in = -kInf;
      double t_out = kInf;
      for (int i = 0; i < 3; ++i) {
        if (u_[i] != 0.0) {
          const double t0 = (r.a[i] - e[i]) / u_[i];
          const double t1 = (r.b[i] - e[i]) / u_[i];
          t_in = std::max(t_in, std::min(t0, t1));
          t_out = std::min(t_out, std::max(t0, t1));
        } else if (e[i] <= r.a[i] || e[i] >= r.b[i]) {
          return kInf;  // the line runs beside the box
        }
      }
      return t_in < t_out ? t_in : kInf;
    }
    case RegionShape::kHalfSpace: {
      const double un = u_.dot(r.b);
      const double side = (r.a - e).dot(r.b);  // > 0: E on the allowed side
      if (un > 0.0) {
        return side / un;
      }
      return side > 0.0 ? kInf : -kInf;  // parallel or receding: never entered ahead of E
    }
  }
  return kInf;
}

Vector3 FixtureSet::shape(const Vector3& reference) const noexcept {
  Vector3 y = reference;
  const InsertionAxis& a = config_.axis;
  if (a.mode != AxisMode::kOff) {
    const Vector3 d = y - a.entry_m;
    const double s = u_.dot(d);
    const double g = a.mode == AxisMode::kGuide ? a.guide_factor : 0.0;
    // On a constrain line a region across it ahead of E is an obstacle on the path: the
    // reference stops where the line enters it (line_block_m_), like a depth stop. A push to the
    // nearest surface would leave the line, or flip past the region once beyond its middle.
    const double s_line = a.mode == AxisMode::kConstrain ? std::min(s, line_block_m_) : s;
    y = a.entry_m + s_line * u_ + g * (d - s * u_);
  }
  // The one-sided constraints, twice: a push out of one region may enter another or pass the
  // stop; the hard check on the command (admissible()) is the guarantee, this keeps the
  // reference consistent with it.
  for (int pass = 0; pass < 2; ++pass) {
    const double past = stop_violation(y);
    if (past > 0.0) {
      y -= past * u_;
    }
    for (int i = 0; i < config_.region_count; ++i) {
      const FixtureRegion& r = config_.regions[static_cast<std::size_t>(i)];
      if (region_violation(r, y) > 0.0) {
        y = push_out(r, y);
      }
    }
    if (region_violation(workspace_, y) > 0.0) {
      y = push_out(workspace_, y);
    }
  }
  return y;
}

double FixtureSet::region_violation_at(int index, const Vector3& p) const noexcept {
  if (index == kWorkspaceRegion) {
    return region_violation(workspace_, p);
  }
  if (index < 0 || index >= config_.region_count) {
    return -std::numeric_limits<double>::infinity();
  }
  return region_violation(config_.regions[static_cast<std::size_t>(index)], p);
}

double FixtureSet::violation(const Vector3& p) const noexcept {
  double v = std::max(stop_violation(p), region_violation(workspace_, p));
  for (int i = 0; i < config_.region_count; ++i) {
    v = std::max(v, region_violation(config_.regions[static_cast<std::size_t>(i)], p));
  }
  return v;
}

bool FixtureSet::admissible(const Vector3& from, const Vector3& to) const noexcept {
  if (!to.allFinite()) {
    return false;
  }
  const double tol = config_.tolerance_m;
  const auto ok = [&](double v_to, double v_from) noexcept {
    return v_to <= std::max(tol, v_from);
  };
  if (!ok(stop_violation(to), stop_violation(from)) ||
      !ok(region_violation(workspace_, to), region_violation(workspace_, from))) {
    return false;
  }
  for (int i = 0; i < config_.region_count; ++i) {
    const FixtureRegion& r = config_.regions[static_cast<std::size_t>(i)];
    if (!ok(region_violation(r, to), region_violation(r, from))) {
      return false;
    }
  }
  return true;
}

Matrix3 FixtureSet::aligned(const Matrix3& desired) const noexcept {
  if (!aligns_tool()) {
    return desired;
  }
  const Quaternion turn = Quaternion::FromTwoVectors(desired.col(2), u_);
  return turn.toRotationMatrix() * desired;
}

FixtureMetrics FixtureSet::metrics(const Vector3& p) const noexcept {
  FixtureMetrics m;
  const InsertionAxis& a = config_.axis;
  if (a.mode != AxisMode::kOff) {
    const Vector3 d = p - a.entry_m;
    m.depth_m = u_.dot(d);
    m.axis_distance_m = (d - m.depth_m * u_).norm();
    const double stop = a.depth_stop ? stop_depth_m_ : (a.target_m - a.entry_m).norm();
    m.to_stop_m = stop - m.depth_m;
  }
  for (int i = 0; i < config_.region_count; ++i) {
    if (region_violation(config_.regions[static_cast<std::size_t>(i)], p) > -kContactBandM) {
      m.region_contact = i;
      return m;
    }
  }
  if (region_violation(workspace_, p) > -kContactBandM) {
    m.region_contact = kWorkspaceRegion;
  }
  return m;
}

}  // namespace teleop::control
