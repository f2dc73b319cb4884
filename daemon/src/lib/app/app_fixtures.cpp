// TeleopApp, real-time part: the fixtures' run-time changes (teleopctl fixture ...), their
// contact events, and the force rendered to the master each cycle (docs/fixtures.md). Nothing
// here allocates, locks, logs or blocks.
#include "teleop/daemon/app/teleop_app.hpp"

namespace teleop::daemon {

namespace {

const char* change_text(FixtureChangeKind kind, control::AxisMode mode) noexcept {
  switch (kind) {
    case FixtureChangeKind::kSetAxis:
      return mode == control::AxisMode::kConstrain ? "constrain axis set"
             : mode == control::AxisMode::kGuide   ? "guide axis set"
                                                   : "axis off";
    case FixtureChangeKind::kAddRegion:
      return "region added";
    case FixtureChangeKind::kClearAxis:
      return "axis cleared";
    case FixtureChangeKind::kClearRegions:
      return "regions cleared";
    case FixtureChangeKind::kClearAll:
      return "all cleared";
  }
  return "changed";
}

}  // namespace

const char* TeleopApp::change_fixtures(const FixtureChange& change, hal::TimeNs now_ns,
                                       CommandResult& result) noexcept {
  result = CommandResult::kRejected;
  if (sm_.following()) {
    return "fixture changes need the clutch out";
  }
  control::FixtureConfig next = controller_->fixtures().config();
  switch (change.kind) {
    case FixtureChangeKind::kSetAxis:
      next.axis = to_axis(change.axis, cfg_.fixtures.axis);
      break;
    case FixtureChangeKind::kAddRegion:
      if (next.region_count >= control::kMaxFixtureRegions) {
        return "all 8 regions are in use; clear them first";
      }
      next.regions[static_cast<std::size_t>(next.region_count++)] = to_region(change.region);
      break;
    case FixtureChangeKind::kClearAxis:
      next.axis.mode = control::AxisMode::kOff;
      break;
    case FixtureChangeKind::kClearRegions:
      next.region_count = 0;
      break;
    case FixtureChangeKind::kClearAll:
      next.axis.mode = control::AxisMode::kOff;
      next.region_count = 0;
      break;
  }
  // The server validated the change against the workspace (validate()); here: what only the loop
  // knows, where the tip is. A fixture that starts with the tip past its stop or inside it would
  // push the slave out on the next engagement: refused.
  control::FixtureSet trial(controller_->config().slave.workspace.min_m,
                            controller_->config().slave.workspace.max_m);
  if (!trial.adopt(next)) {
    result = CommandResult::kInvalidValue;
    return "fixture not usable (not finite, or degenerate)";
  }
  const teleop::Vector3 tip = controller_->chain().forward(controller_->command()).translation();
  if (trial.violation(tip) > next.tolerance_m) {
    return "the tip is inside that fixture; move it out first";
  }
  (void)controller_->set_fixtures(next);  // adopt() accepted it above
  publish_fixture_config();
  result = CommandResult::kOk;
  events_.emit(EventCode::kFixtureChanged, Severity::kInfo, now_ns,
               change_text(change.kind, next.axis.mode), static_cast<double>(next.region_count));
  return "";
}

void TeleopApp::zero_force() noexcept {
  haptics_.zero();
  last_force_ = control::HapticOutput{};
  master_->set_force(teleop::Vector3::Zero());
}

// Step 5b: the force for the master from the slave's deviation from the hand's demand, mapped
// back to the master frame (docs/fixtures.md). Zero at once unless following with a valid sample
// and a controller step; always sent, so a stale command never lingers.
void TeleopApp::render_force(const hal::MasterSample& sample, bool master_ok,
                             const CycleInfo& info) noexcept {
  control::HapticInput in;
  in.active = cfg_.haptics.enabled && sm_.following() && stepped_this_cycle_ && master_ok &&
              last_output_.flags.engaged && sample.status == hal::MasterStatus::kOk &&
              !sample.force_fault;
  in.dt_s = static_cast<double>(info.dt_ns) * 1e-9;
  // The observer's hand position: the tremor-filtered master the force law uses. The raw
  // encoder's one-count toggles (0.055 mm on an Omni) carry no measurable energy, but against a
  // held force each looks like a few uJ exchanged, and enough of them spend the tolerance and make
  // the passivity controller damp a velocity that jumps by a count per cycle.
  in.hand_position_m = last_output_.master_filtered;
  if (in.active) {
    const control::TeleopControllerConfig& c = controller_->config();
    in.deviation_m = c.mapping.registration.transpose() *
                     c.mapping.k.cwiseProduct(last_output_.predicted_reference_position -
                                              last_output_.commanded_pose.position);
  }
  if (!sm_.following()) {
    haptics_.zero();  // a new engagement starts the observer afresh; a gap within one does not
  }
  last_force_ = haptics_.step(in);
  master_->set_force(last_force_.force_n);
  const double norm = last_force_.force_n.norm();
  HapticStatus& h = snapshot_.haptics;
  h.max_force_n = std::max(h.max_force_n, norm);
  h.clamped_cycles += last_force_.clamped ? 1U : 0U;
  const bool pc = last_force_.passivity_damping > 0.0;
  h.passivity_cycles += pc ? 1U : 0U;
  if (pc && !passivity_prev_) {
    events_.emit(EventCode::kPassivity, Severity::kWarning, info.wake_ns, {},
                 last_force_.energy_j * 1e3, last_force_.passivity_damping);
  }
  passivity_prev_ = pc;
}

// The fixtures in use, into the status: at construction and after each accepted change, not
// every cycle (they change only then).
void TeleopApp::publish_fixture_config() noexcept {
  const control::FixtureSet& set = controller_->fixtures();
  const control::InsertionAxis& axis = set.config().axis;
  FixtureStatus& f = snapshot_.fixtures;
  f.axis.mode = axis.mode;
  for (int i = 0; i < 3; ++i) {
    f.axis.entry_m[static_cast<std::size_t>(i)] = axis.entry_m[i];
    f.axis.target_m[static_cast<std::size_t>(i)] = axis.target_m[i];
  }
  f.axis.guide_factor = axis.guide_factor;
  f.axis.depth_stop = axis.depth_stop;
  f.axis.depth_margin_m = axis.depth_margin_m;
  f.axis.align_tool = axis.align_tool;
  f.region_count = static_cast<std::uint8_t>(set.config().region_count);
  for (std::size_t i = 0; i < f.region_count; ++i) {
    const control::FixtureRegion& r = set.config().regions[i];
    RegionSpec& s = f.regions[i];
    s.shape = r.shape;
    s.radius_m = r.radius_m;
    for (int j = 0; j < 3; ++j) {
      s.a[static_cast<std::size_t>(j)] = r.a[j];
      s.b[static_cast<std::size_t>(j)] = r.b[j];
    }
  }
  snapshot_.haptics.enabled = cfg_.haptics.enabled;
}

// Step 7: where the commanded tip is against the fixtures; a contact's start and end go to the
// journal.
void TeleopApp::update_fixtures(hal::TimeNs now_ns) noexcept {
  const control::FixtureSet& set = controller_->fixtures();
  const teleop::Vector3 tip = last_output_.commanded_pose.position;
  const control::FixtureMetrics m = set.metrics(tip);
  FixtureStatus& f = snapshot_.fixtures;
  f.axis_distance_m = m.axis_distance_m;
  f.depth_m = m.depth_m;
  f.to_stop_m = m.to_stop_m;
  f.region_contact = m.region_contact;
  // A cycle without a controller step while following (a short stale gap) holds the last
  // command: the contact is the held one's.
  const bool following = sm_.following();
  f.limited = following && stepped_this_cycle_ && last_output_.flags.fixture_limited;
  f.guarded = following && stepped_this_cycle_ && last_output_.flags.fixture_guarded;
  f.guarded_cycles += f.guarded ? 1U : 0U;
  const control::InsertionAxis& axis = set.config().axis;
  // A contact begins within kContactBandM of the boundary and ends kReleaseBandM from it: a hand
  // hovering at a wall does not flood the journal.
  const bool stop_on = axis.mode != control::AxisMode::kOff && axis.depth_stop;
  const bool at_stop =
      following && stop_on &&
      m.to_stop_m <
          (contact_prev_ == kStopContact ? kReleaseBandM : control::FixtureSet::kContactBandM);
  int contact = !following ? -1 : at_stop ? kStopContact : m.region_contact;
  if (following && contact < 0 && contact_prev_ >= 0 && contact_prev_ != kStopContact &&
      set.region_violation_at(contact_prev_, tip) > -kReleaseBandM) {
    contact = contact_prev_;  // still near the region it touched
  }
  f.contact_cycles += contact >= 0 ? 1U : 0U;
  if (contact != contact_prev_) {
    const char* what = contact == kStopContact                            ? "depth stop reached"
                       : contact == control::FixtureSet::kWorkspaceRegion ? "workspace wall"
                       : contact >= 0                                     ? "region contact"
                                                                          : "contact released";
    events_.emit(EventCode::kFixtureContact, Severity::kInfo, now_ns, what, m.to_stop_m * 1e3,
                 m.axis_distance_m * 1e3, static_cast<double>(contact));
    contact_prev_ = contact;
  }
  HapticStatus& h = snapshot_.haptics;
  for (int i = 0; i < 3; ++i) {
    h.force_n[static_cast<std::size_t>(i)] = last_force_.force_n[i];
  }
  h.force_norm_n = last_force_.force_n.norm();
  h.energy_j = last_force_.energy_j;
  h.min_energy_j = std::min(h.min_energy_j, h.energy_j);
  h.passivity_damping = last_force_.passivity_damping;
}

}  // namespace teleop::daemon
