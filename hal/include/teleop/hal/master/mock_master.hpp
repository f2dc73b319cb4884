#pragma once
// The mock master (embedded default backend): scripted motions with tremor, a button schedule and
// fault injection; joint and gimbal angles consistent with the position through the Omni model.
#include <cstddef>
#include <random>
#include <vector>

#include "teleop/hal/master/generated_master.hpp"
#include "teleop/hal/master/omni_kinematics.hpp"

namespace teleop::hal {

/// Mock master device (see MockMasterConfig and docs/master-hal.md).
class MockMaster final : public GeneratedMaster {
 public:
  /// Validates the configuration (throws MasterError naming the field and what is allowed,
  /// including a scenario that leaves the Omni's reach). `clock` must outlive the device.
  MockMaster(const MasterConfig& config, Clock& clock);

  /// Every rule the constructor enforces on `config` (rate, stale age, the mock's parameters and
  /// the scenario staying inside the Omni's reach), in one pass; fields are paths in MasterConfig
  /// ("rate_hz", "mock.radius_m", "mock.tremor.components[0].frequency_hz"). Empty = ok.
  static std::vector<teleop::FieldIssue> validate(const MasterConfig& config);
  ~MockMaster() override;
  MockMaster(const MockMaster&) = delete;
  MockMaster& operator=(const MockMaster&) = delete;
  MockMaster(MockMaster&&) = delete;
  MockMaster& operator=(MockMaster&&) = delete;

  void open() override;
  void close() noexcept override;
  [[nodiscard]] const MasterDeviceInfo& info() const noexcept override { return info_; }

  /// Noise-free scenario position [m] and velocity [m/s] at `t_s` [s] since start (no tremor,
  /// no faults): the reference the tests and the closed-loop simulations compare against.
  void reference(double t_s, teleop::Vector3& position_m,
                 teleop::Vector3& velocity_mps) const noexcept;

 protected:
  bool produce(TimeNs t_ns, TimeNs stamp_ns, MasterSample& out) noexcept override;
  void on_start() override;

 private:
  MockMasterConfig config_;
  teleop::hal::OmniKinematics model_;
  teleop::Matrix3 orientation_;
  MasterDeviceInfo info_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::size_t next_button_{0};
  std::uint32_t buttons_{0};
};

}  // namespace teleop::hal
