#pragma once
// Virtual fixtures on the slave tip (docs/fixtures.md): an insertion axis from an entry point E to
// a target T (guide: off-axis motion scaled down; constrain: motion on the line only), a depth stop
// at T (minus a margin) along the axis, and forbidden regions (spheres, boxes, half-spaces; the
// workspace box is a keep-in box). Everything is in the slave base frame [m].
//
// Two layers: shape() maps the reference the hand demands to the reference the slave may follow
// (continuous, piecewise affine), and admissible() is the hard check of a commanded tip against
// the one-sided constraints (depth stop, regions), used as the last guard on the joint command.
// Construction and configure() validate; every other member is noexcept and allocation-free.
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "teleop/core/enum_names.hpp"
#include "teleop/core/field_issue.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control {

/// The most forbidden regions a FixtureSet holds (besides the workspace box).
inline constexpr int kMaxFixtureRegions = 8;

/// How the insertion axis acts.
enum class AxisMode : std::uint8_t {
  kOff,        ///< no axis (and no depth stop)
  kGuide,      ///< off-axis motion of the slave is the hand's times guide_factor
  kConstrain,  ///< the slave tip moves on the line only (and the tool is aligned with it)
};
/// YAML / socket spellings of the axis modes.
inline constexpr EnumNames<AxisMode, 3> kAxisModeNames{{
    {AxisMode::kOff, "off"},
    {AxisMode::kGuide, "guide"},
    {AxisMode::kConstrain, "constrain"},
}};

/// Shape of a forbidden region.
enum class RegionShape : std::uint8_t {
  kSphere,     ///< centre `a`, radius `radius_m`
  kBox,        ///< axis-aligned, corners `a` (min) and `b` (max)
  kHalfSpace,  ///< the side of the plane through `a` that the unit normal `b` points into
};
/// YAML / socket spellings of the region shapes.
inline constexpr EnumNames<RegionShape, 3> kRegionShapeNames{{
    {RegionShape::kSphere, "sphere"},
    {RegionShape::kBox, "box"},
    {RegionShape::kHalfSpace, "half_space"},
}};

/// One region the tip may not enter (or, keep_in, may not leave).
struct FixtureRegion {
  RegionShape shape{RegionShape::kSphere};  ///< sphere, box or half-space
  Vector3 a{Vector3::Zero()};               ///< sphere centre / box min / plane point [m]
  Vector3 b{Vector3::Zero()};               ///< box max [m] / half-space normal (unit on use)
  double radius_m{0.0};                     ///< sphere radius [m], > 0
  bool keep_in{false};  ///< forbidden is the outside (the workspace box); else the inside
};

/// The insertion axis and its depth stop.
struct InsertionAxis {
  AxisMode mode{AxisMode::kOff};      ///< off, guide or constrain
  Vector3 entry_m{Vector3::Zero()};   ///< entry point E [m]
  Vector3 target_m{Vector3::Zero()};  ///< target T [m]; |T - E| >= kMinAxisLengthM
  double guide_factor{0.2};           ///< guide: off-axis slave motion / the hand's, 0..1
  bool depth_stop{true};              ///< the tip never passes T - depth_margin_m along the axis
  double depth_margin_m{0.0};         ///< the stop lies this far before T [m], 0..|T - E|
  bool align_tool{true};              ///< constrain: the tool z axis is turned onto E -> T
  double capture_speed_m_s{0.005};    ///< an anchor off the fixture is brought onto it this fast
  double align_rate_rad_s{0.5};       ///< align_tool: largest turn rate of the alignment [rad/s]
};

/// Every fixture (the workspace box is added by the controller, not listed here).
struct FixtureConfig {
  InsertionAxis axis{};                                     ///< the insertion axis
  std::array<FixtureRegion, kMaxFixtureRegions> regions{};  ///< forbidden regions
  int region_count{0};                                      ///< used entries of `regions`
  /// How far a commanded tip may lie inside a forbidden side before the guard acts [m]
  /// (numerical slack of the IK's linearisation).
  double tolerance_m{1e-6};
};

/// The shortest insertion axis accepted [m].
inline constexpr double kMinAxisLengthM = 1e-3;

/// Every rule configure() enforces, in one pass. Fields are named as the YAML keys under
/// `fixtures:`: "axis.entry_m", "axis.guide_factor", "regions[2].radius_m", and per shape
/// "regions[i].centre_m" (sphere), "regions[i].min_m" / "max_m" (box), "regions[i].point_m" /
/// "normal" (half-space), "regions" (too many);
/// `workspace_min`/`workspace_max` [m]: E, T and every region's defining points must lie inside
/// the workspace box. Empty = valid.
std::vector<FieldIssue> validate(const FixtureConfig& config, const Vector3& workspace_min,
                                 const Vector3& workspace_max);

/// Where a tip is with respect to the fixtures (for status, telemetry and events).
struct FixtureMetrics {
  double axis_distance_m{0.0};  ///< distance from the axis line [m] (0 without an axis)
  double depth_m{0.0};          ///< position along E -> T from E [m] (0 without an axis)
  double to_stop_m{0.0};        ///< distance left to the depth stop along the axis [m] (< 0: past)
  int region_contact{-1};       ///< the first region the tip touches or is in (0-based, -1: none;
                                ///< the workspace box is kWorkspaceRegion)
};

/// A set of fixtures with its workspace box.
class FixtureSet {
 public:
  /// `region_contact` value of the workspace box.
  static constexpr int kWorkspaceRegion = kMaxFixtureRegions;
  /// A tip within this of a boundary counts as touching it (region_contact) [m].
  static constexpr double kContactBandM = 1e-4;

  /// No fixtures, the workspace box `workspace_min`..`workspace_max` [m] (min < max per axis).
  FixtureSet(const Vector3& workspace_min, const Vector3& workspace_max) noexcept;

  /// Replaces the fixtures; false (nothing changed) if validate() finds a problem. Builds the
  /// messages of validate(): not for the real-time path.
  bool configure(const FixtureConfig& config) noexcept;
  /// Replaces the fixtures without validate()'s messages (real-time safe). The caller has
  /// validated them (validate(), e.g. the control socket); this only refuses (false, nothing
  /// changed) what the arithmetic cannot take: a non-finite number, an axis shorter than
  /// kMinAxisLengthM, a margin outside the axis, a radius <= 0, a zero normal, an empty box, a
  /// region count out of range.
  bool adopt(const FixtureConfig& config) noexcept;
  /// Removes every fixture (the workspace box stays).
  void clear() noexcept;
  /// The fixtures in use.
  [[nodiscard]] const FixtureConfig& config() const noexcept { return config_; }
  /// Whether any fixture beyond the workspace box is active.
  [[nodiscard]] bool active() const noexcept {
    return config_.axis.mode != AxisMode::kOff || config_.region_count > 0;
  }

  /// The reference the slave may follow for the demanded `reference` [m]: projected (constrain)
  /// or scaled (guide) toward the axis, held at the depth stop, pushed out of every forbidden
  /// region. Continuous in `reference`; the identity where no fixture acts.
  [[nodiscard]] Vector3 shape(const Vector3& reference) const noexcept;

  /// The largest violation of a one-sided constraint (depth stop, forbidden regions, workspace)
  /// at tip `p` [m]: > 0 how far inside a forbidden side, <= 0 free.
  [[nodiscard]] double violation(const Vector3& p) const noexcept;
  /// A commanded move of the tip from `from` to `to` [m] is admissible when no constraint is
  /// violated at `to` by more than the tolerance or by more than it was at `from` (a tip already
  /// inside may only get out).
  [[nodiscard]] bool admissible(const Vector3& from, const Vector3& to) const noexcept;

  /// The tool orientation the slave should aim at for the demanded `desired` one: with
  /// constrain and align_tool, `desired` turned by the smallest rotation that puts its z axis
  /// along E -> T; else `desired` unchanged.
  [[nodiscard]] Matrix3 aligned(const Matrix3& desired) const noexcept;
  /// Whether the orientation is aligned by aligned() (constrain and align_tool).
  [[nodiscard]] bool aligns_tool() const noexcept {
    return config_.axis.mode == AxisMode::kConstrain && config_.axis.align_tool;
  }

  /// The violation of region `index` at `p` [m] (> 0 inside its forbidden side; index
  /// kWorkspaceRegion: the workspace box); -inf for an index not in use.
  [[nodiscard]] double region_violation_at(int index, const Vector3& p) const noexcept;
  /// Whether `p` [m] lies on the workspace box's boundary or outside it.
  [[nodiscard]] bool at_workspace_boundary(const Vector3& p) const noexcept {
    return region_violation(workspace_, p) > -1e-9;
  }
  /// Where `p` [m] is with respect to the fixtures.
  [[nodiscard]] FixtureMetrics metrics(const Vector3& p) const noexcept;

 private:
  /// Depth-stop violation at `p` [m] (> 0: past the stop); -inf without a stop.
  [[nodiscard]] double stop_violation(const Vector3& p) const noexcept;
  /// Violation of region `r` at `p` [m] (> 0: inside the forbidden side).
  [[nodiscard]] static double region_violation(const FixtureRegion& r, const Vector3& p) noexcept;
  /// The smallest depth along E -> T at which the axis line is inside region `r` (+inf: never;
  /// -inf: from behind E on).
  [[nodiscard]] double line_entry_depth(const FixtureRegion& r) const noexcept;
  /// `p` moved to the nearest point of the allowed side of `r`.
  [[nodiscard]] static Vector3 push_out(const FixtureRegion& r, const Vector3& p) noexcept;

  FixtureConfig config_{};
  FixtureRegion workspace_{};
  Vector3 workspace_min_;
  Vector3 workspace_max_;
  Vector3 u_{Vector3::Zero()};  ///< unit E -> T
  double stop_depth_m_{0.0};    ///< |T - E| - margin [m]
  /// Constrain: the depth where the line first enters a region ahead of E [m] (+inf: none).
  double line_block_m_{std::numeric_limits<double>::infinity()};
};

}  // namespace teleop::control
