#include "teleop/hal/master/master_factory.hpp"

#include "teleop/hal/master/master_error.hpp"
#include "teleop/hal/master/mock_master.hpp"
#include "teleop/hal/master/replay_master.hpp"
#ifdef TELEOP_HAVE_OPENHAPTICS
#include "teleop/hal/master/openhaptics_master.hpp"
#endif

namespace teleop::hal {

std::unique_ptr<MasterDevice> make_master_device(const MasterConfig& config, Clock& clock) {
  switch (config.backend) {
    case MasterBackend::kMock:
      return std::make_unique<MockMaster>(config, clock);
    case MasterBackend::kReplay:
      return std::make_unique<ReplayMaster>(config, clock);
    case MasterBackend::kOpenHaptics:
#ifdef TELEOP_HAVE_OPENHAPTICS
      return make_openhaptics_master(config, clock);
#else
      throw MasterError("master.backend = openhaptics, but " + openhaptics_unavailable_message());
#endif
  }
  throw MasterError("master.backend: unknown value; allowed mock, replay, openhaptics");
}

std::string openhaptics_unavailable_message() {
  return "this teleopd was built without the OpenHaptics SDK (HD/hd.h and libHD not found, or "
         "TELEOP_WITH_OPENHAPTICS=OFF): install the SDK and rebuild with "
         "-DTELEOP_WITH_OPENHAPTICS=ON, or use backend mock or replay";
}

bool openhaptics_backend_available() noexcept {
#ifdef TELEOP_HAVE_OPENHAPTICS
  return true;
#else
  return false;
#endif
}

}  // namespace teleop::hal
