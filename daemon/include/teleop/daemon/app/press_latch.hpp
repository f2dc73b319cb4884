#pragma once
// The clutch's "release and press again" rule, in one place: a level (a button, an engage
// request) sampled once per cycle, its rising edge, and a latch that keeps a held level from
// counting until it has been released. The clutch latches on a disengage over a held button; the
// state machine latches on a refused press and on (re-)entering ready with the clutch held
// (docs/safety.md). Pure logic, RT-safe (no allocation, no lock).

namespace teleop::daemon {

/// A level with its rising edge and a release-before-it-counts-again latch.
class PressLatch {
 public:
  /// Takes this cycle's level. Returns true for a press that counts: a rising edge (released ->
  /// pressed) while not latched. A released level lifts the latch.
  bool update(bool pressed) noexcept {
    const bool rising = pressed && !held_;
    held_ = pressed;
    if (!pressed) {
      latched_ = false;
    }
    return rising && !latched_;
  }

  /// The level held now does not count until it is released (and pressed again). Latched while
  /// released, the next press right away (no update() in between seeing it released) does not
  /// count either.
  void latch() noexcept { latched_ = true; }
  /// latch() when the level is held now.
  void latch_if_held() noexcept { latched_ = latched_ || held_; }
  /// The held level counts again.
  void unlatch() noexcept { latched_ = false; }

  /// The level as the last update() saw it.
  [[nodiscard]] bool held() const noexcept { return held_; }
  /// A held level must be released first.
  [[nodiscard]] bool latched() const noexcept { return latched_; }
  /// The level is held and counts (not latched).
  [[nodiscard]] bool active() const noexcept { return held_ && !latched_; }

 private:
  bool held_{false};     ///< level of the last update()
  bool latched_{false};  ///< held level must be released before it counts again
};

}  // namespace teleop::daemon
