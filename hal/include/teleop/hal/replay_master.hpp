#pragma once
// The replay master: plays a CSV recording at its recorded timing (format in docs/master-hal.md).
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "teleop/control/omni_kinematics.hpp"
#include "teleop/hal/generated_master.hpp"

namespace teleop::hal {

/// One row of a master recording.
struct ReplayRow {
  TimeNs t_ns{0};                                                    ///< recording time [ns]
  control::Vector3 position_m{control::Vector3::Zero()};             ///< tip position [m]
  control::Quaternion orientation{control::Quaternion::Identity()};  ///< stylus rotation
  std::uint32_t buttons{0};                                          ///< button bitmask
  std::size_t line{0};                                               ///< line in the file (1-based)
};

/// Parses a recording. Columns are picked by name from the header line (native names `t_s, x_m,
/// y_m, z_m, qw, qx, qy, qz, buttons`; teleopd recorder names `t_s`/`t_ns`, `master_x_m` or
/// `master_raw_x_m`, ..., `master_buttons` are accepted too); without a header the native column
/// order is assumed. `#` starts a comment line. Throws MasterError naming `source` and the line.
[[nodiscard]] std::vector<ReplayRow> parse_replay_csv(std::istream& in, const std::string& source);

/// Writes rows in the native format (header + one line per row, full double precision).
void write_replay_csv(std::ostream& out, const std::vector<ReplayRow>& rows);

/// Replay backend: open() reads the whole file (errors thrown there), start() plays it from its
/// first row; each row is published when its recorded time is reached, with the velocity from
/// the difference to the previous row and joint / gimbal angles from the Omni model. After the
/// last row: stale, or from the start again when `loop` is set.
class ReplayMaster final : public GeneratedMaster {
 public:
  /// Keeps the settings; nothing is read before open(). `clock` must outlive the device.
  ReplayMaster(const MasterConfig& config, Clock& clock);
  ~ReplayMaster() override;
  ReplayMaster(const ReplayMaster&) = delete;
  ReplayMaster& operator=(const ReplayMaster&) = delete;
  ReplayMaster(ReplayMaster&&) = delete;
  ReplayMaster& operator=(ReplayMaster&&) = delete;

  /// Reads and validates the file; throws MasterError (file, line, what is wrong).
  void open() override;
  void close() noexcept override;
  [[nodiscard]] const MasterDeviceInfo& info() const noexcept override { return info_; }

  /// The rows read by open().
  [[nodiscard]] const std::vector<ReplayRow>& rows() const noexcept { return rows_; }
  /// Duration of one pass [ns] (last - first row, plus one mean row interval when looping).
  [[nodiscard]] TimeNs pass_ns() const noexcept { return pass_ns_; }

 protected:
  bool produce(TimeNs t_ns, TimeNs stamp_ns, MasterSample& out) noexcept override;
  void on_start() override;

 private:
  struct Prepared {
    control::Vector3 velocity_mps;
    control::Vector3 joints_rad;
    control::Vector3 gimbal_rad;
  };
  ReplayMasterConfig config_;
  control::OmniKinematics model_;
  MasterDeviceInfo info_;
  std::vector<ReplayRow> rows_;
  std::vector<Prepared> prepared_;
  TimeNs pass_ns_{0};
  std::size_t cursor_{0};
  std::uint64_t pass_{0};
  bool any_published_{false};
};

}  // namespace teleop::hal
