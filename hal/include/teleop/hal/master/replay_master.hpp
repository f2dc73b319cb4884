#pragma once
// The replay master: plays a CSV recording at its recorded timing (format in docs/master-hal.md).
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "teleop/hal/master/generated_master.hpp"
#include "teleop/hal/master/omni_kinematics.hpp"

namespace teleop::hal {

/// One row of a master recording.
struct ReplayRow {
  TimeNs t_ns{0};                                                  ///< recording time [ns]
  teleop::Vector3 position_m{teleop::Vector3::Zero()};             ///< tip position [m]
  teleop::Quaternion orientation{teleop::Quaternion::Identity()};  ///< stylus rotation
  std::uint32_t buttons{0};                                        ///< button bitmask
  std::size_t line{0};                                             ///< line in the file (1-based)
};

/// Bounds of a replay file, each refused with the line and what is allowed (docs/master-hal.md).
/// The defaults fit a long recording: the native format is at most about 180 bytes per row, so a
/// million rows (16.7 min at 1 kHz, 2.8 h at 100 Hz) is at most about 180 MB of text; teleopd's
/// recorder CSV (379 bytes per row measured) fits 256 MiB for about 11.8 min at 1 kHz. The rows
/// and their prepared angles take 152 bytes each in memory (152 MB at the row limit).
struct ReplayLimits {
  std::size_t max_bytes{256UL * 1024 * 1024};  ///< file size [bytes]
  std::size_t max_rows{1'000'000};             ///< data rows
  std::size_t max_columns{256};                ///< fields per line (the recorder writes 42)
  std::size_t max_line_chars{16384};           ///< characters per line
};

/// Largest time value [s] (3.2 years: CLOCK_MONOTONIC stamps of a long-running host fit); times
/// are >= 0, also with `t_ns` columns (then [ns], up to 1e17).
inline constexpr double kReplayMaxTimeS = 1e8;
/// Longest recording: last row time minus first row time [ns] (24 h).
inline constexpr TimeNs kReplayMaxSpanNs = 86'400LL * 1'000'000'000LL;
/// Largest absolute position coordinate [m] (the Omni's workspace is about 0.2 m).
inline constexpr double kReplayMaxPositionM = 2.0;
/// Largest absolute quaternion component.
inline constexpr double kReplayMaxQuaternionComponent = 1.5;
/// Quaternion norm range accepted before normalising.
inline constexpr double kReplayMinQuaternionNorm = 0.5;
/// Upper end of the accepted quaternion norm.
inline constexpr double kReplayMaxQuaternionNorm = 1.5;

/// Parses a recording from its text (the whole file; also the fuzzing entry point). Columns are
/// picked by name from the header line (native names `t_s, x_m, y_m, z_m, qw, qx, qy, qz,
/// buttons`; teleopd recorder names `t_s`/`t_ns`, `master_x_m` or `master_raw_x_m`, ...,
/// `master_buttons` are accepted too); without a header the native column order is assumed. `#`
/// starts a comment line. Times are in 0..kReplayMaxTimeS and strictly increasing, spanning at
/// most kReplayMaxSpanNs; positions within +-kReplayMaxPositionM; quaternion components within
/// +-1.5 and its norm 0.5..1.5; buttons an integer 0..255. Throws MasterError naming `source`,
/// the line, the column and what is allowed.
[[nodiscard]] std::vector<ReplayRow> parse_replay_csv(std::string_view text,
                                                      const std::string& source,
                                                      const ReplayLimits& limits = {});

/// Reads the recording at `path` (a regular file of at most `limits.max_bytes`) and parses it
/// (parse_replay_csv); what ReplayMaster::open() does before it prepares the rows, and what the
/// configuration loader checks. Throws MasterError naming the file.
[[nodiscard]] std::vector<ReplayRow> load_replay_file(const std::string& path,
                                                      const ReplayLimits& limits = {});

/// Writes rows in the native format (header + one line per row, full double precision).
void write_replay_csv(std::ostream& out, const std::vector<ReplayRow>& rows);

/// Replay backend: open() reads the whole file (errors thrown there), start() plays it from its
/// first row, with playback time 0 at the first poll() after start() (`start: first_poll`, the
/// first row is then the first sample read) or at start() (`start: start`); each row is
/// published when its recorded time is reached, with the velocity from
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

  /// Reads the file (a regular file of at most ReplayLimits::max_bytes) and validates it; throws
  /// MasterError (file, line, column, what is allowed).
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
    teleop::Vector3 velocity_mps;
    teleop::Vector3 joints_rad;
    teleop::Vector3 gimbal_rad;
  };
  ReplayMasterConfig config_;
  teleop::hal::OmniKinematics model_;
  MasterDeviceInfo info_;
  std::vector<ReplayRow> rows_;
  std::vector<Prepared> prepared_;
  TimeNs pass_ns_{0};
  std::size_t cursor_{0};
  std::uint64_t pass_{0};
  bool any_published_{false};
};

}  // namespace teleop::hal
