#include "teleop/hal/master/replay_master.hpp"

#include <string>

#include "teleop/hal/io/bounded_file.hpp"
#include "teleop/hal/master/master_error.hpp"

namespace teleop::hal {

ReplayMaster::ReplayMaster(const MasterConfig& config, Clock& clock)
    : GeneratedMaster(clock, config.rate_hz, config.stale_age_ms, config.replay.drive),
      config_(config.replay),
      model_(config.replay.geometry) {
  info_.model = "replay";
  info_.serial = config_.path;
  set_origin_at_first_poll(config_.start == ReplayStart::kFirstPoll);
}

ReplayMaster::~ReplayMaster() {
  stop();
}

std::vector<ReplayRow> load_replay_file(const std::string& path, const ReplayLimits& limits) {
  if (path.empty()) {
    throw MasterError("master.replay.path is empty: name the CSV recording to play");
  }
  std::string text;
  try {
    text = read_bounded_file(path, limits.max_bytes);
  } catch (const FileReadError& e) {
    throw MasterError("replay file '" + path + "': " + e.reason());
  }
  return parse_replay_csv(text, path, limits);
}

void ReplayMaster::open() {
  std::vector<ReplayRow> rows = load_replay_file(config_.path);
  std::vector<Prepared> prepared(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    Prepared& p = prepared[i];
    p.velocity_mps = teleop::Vector3::Zero();
    if (i > 0) {
      const double dt = static_cast<double>(rows[i].t_ns - rows[i - 1].t_ns) * 1e-9;
      p.velocity_mps = (rows[i].position_m - rows[i - 1].position_m) / dt;
    }
    p.joints_rad = model_.inverse_position(rows[i].position_m).joints_rad;
    p.gimbal_rad =
        model_.gimbal_for_orientation(p.joints_rad, rows[i].orientation.toRotationMatrix());
  }
  pass_ns_ = rows.back().t_ns - rows.front().t_ns;
  if (config_.loop) {
    // One mean row interval between the last row and the first of the next pass.
    pass_ns_ += rows.size() > 1 ? pass_ns_ / static_cast<TimeNs>(rows.size() - 1) : period_ns();
  }
  rows_ = std::move(rows);
  prepared_ = std::move(prepared);
  force_channel().set_max_force_n(info_.max_force_n);
  set_opened(true);
}

void ReplayMaster::close() noexcept {
  stop();
  set_opened(false);
}

void ReplayMaster::on_start() {
  cursor_ = 0;
  pass_ = 0;
  any_published_ = false;
}

bool ReplayMaster::produce(TimeNs t_ns, TimeNs stamp_ns, MasterSample& out) noexcept {
  if (rows_.empty()) {
    return false;
  }
  TimeNs within = t_ns;
  if (config_.loop && pass_ns_ > 0) {
    const auto pass = static_cast<std::uint64_t>(t_ns / pass_ns_);
    within = t_ns % pass_ns_;
    if (pass != pass_) {
      pass_ = pass;
      cursor_ = 0;
      any_published_ = false;
    }
  }
  const TimeNs t0 = rows_.front().t_ns;
  const std::size_t before = cursor_;
  while (cursor_ < rows_.size() && rows_[cursor_].t_ns - t0 <= within) {
    ++cursor_;
  }
  if (cursor_ == 0 || (cursor_ == before && any_published_)) {
    return false;  // no new row due: the reader sees the sample age and reports stale
  }
  any_published_ = true;
  const std::size_t i = cursor_ - 1;
  const ReplayRow& row = rows_[i];
  const Prepared& p = prepared_[i];
  out.timestamp_ns = stamp_ns - (within - (row.t_ns - t0));
  out.set_position(row.position_m);
  out.set_orientation(row.orientation);
  out.set_velocity(p.velocity_mps);
  out.joint_angles_rad = {p.joints_rad.x(), p.joints_rad.y(), p.joints_rad.z()};
  out.gimbal_angles_rad = {p.gimbal_rad.x(), p.gimbal_rad.y(), p.gimbal_rad.z()};
  out.buttons = row.buttons;
  out.status = MasterStatus::kOk;
  return true;
}

}  // namespace teleop::hal
