// The drive layer encodes its RPDOs and decodes its TPDOs by the PDO mapping it configures (offsets
// computed once from the PdoMapping objects written to 0x1600/0x1A00), checked against the mapping
// itself and end to end against the emulator, which decodes by the mapping it was configured with.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include "alloc_counter.hpp"
#include "drive_rig.hpp"
#include "teleop/hal/can/can_codec.hpp"
#include "teleop/hal/canopen/errors.hpp"
#include "teleop/hal/canopen/pdo.hpp"
#include "teleop/hal/canopen/pdo_offsets.hpp"
#include "teleop/hal/canopen/protocol.hpp"

namespace co = teleop::hal::canopen;
using teleop::hal::CanFrame;
using teleop::test::DriveRig;

namespace {

/// Bit offset and length [bits] of object `index` in `mapping`, walking the entries ({-1, 0} when
/// not mapped).
std::pair<int, int> bits_of(const co::PdoMapping& mapping, std::uint16_t index) {
  int bit = 0;
  for (const co::PdoEntry& e : mapping.view()) {
    if (e.index == index) {
      return {bit, e.bits};
    }
    bit += e.bits;
  }
  return {-1, 0};
}

/// put_pdo_field at `field` writes the same bytes as the mapping's own bit packing of `index`.
void expect_field_matches_mapping(const co::PdoMapping& mapping, std::uint16_t index,
                                  co::PdoField field, std::uint32_t value) {
  const auto [bit, bits] = bits_of(mapping, index);
  ASSERT_GE(bit, 0) << std::hex << index << " not in the mapping";
  EXPECT_EQ(8 * field.size, bits) << "object 0x" << std::hex << index;
  CanFrame by_offsets{};
  ASSERT_TRUE(co::put_pdo_field(by_offsets, field, value));
  std::array<std::uint8_t, teleop::hal::kCanFdMaxLen> by_mapping{};
  co::pack_bits(by_mapping, bit, bits, value);
  for (std::size_t i = 0; i < by_mapping.size(); ++i) {
    EXPECT_EQ(by_offsets.data[i], by_mapping[i])
        << "object 0x" << std::hex << index << " byte " << std::dec << i;
  }
}

co::DriveSystemConfig control_first_config() {
  co::DriveSystemConfig cfg = teleop::test::six_drive_config();
  cfg.control_status_cyclic = true;
  cfg.control_status_first = true;
  return cfg;
}

}  // namespace

TEST(PdoOffsets, DefaultLayoutOffsetsMatchItsMapping) {
  const co::DrivePdoLayout l = co::make_drive_pdo_layout(3, false, 1, 100);
  const co::DrivePdoOffsets o = co::compute_drive_pdo_offsets(l);
  EXPECT_EQ(o.target, (co::PdoField{0, 4}));
  EXPECT_EQ(o.actual, (co::PdoField{0, 4}));
  EXPECT_EQ(o.control_event, (co::PdoField{0, 2}));
  EXPECT_EQ(o.status_event, (co::PdoField{0, 2}));
  EXPECT_FALSE(o.control_cyclic.mapped());
  EXPECT_FALSE(o.status_cyclic.mapped());
  EXPECT_EQ(o.rpdo_len, 4);
  EXPECT_EQ(o.tpdo_len, 4);
  EXPECT_EQ(o.rpdo_event_len, 2);
  EXPECT_EQ(o.tpdo_event_len, 2);
  expect_field_matches_mapping(l.rpdo_cyclic.mapping, co::od::kTargetPosition, o.target,
                               0x89ABCDEFU);
  expect_field_matches_mapping(l.rpdo_event.mapping, co::od::kControlword, o.control_event,
                               0x000FU);
  expect_field_matches_mapping(l.tpdo_cyclic.mapping, co::od::kPositionActual, o.actual,
                               0xFFFFFF85U);
  expect_field_matches_mapping(l.tpdo_event.mapping, co::od::kStatusword, o.status_event, 0x0637U);
}

TEST(PdoOffsets, CyclicControlOffsetsFollowTheMappingOrder) {
  const co::DrivePdoOffsets after =
      co::compute_drive_pdo_offsets(co::make_drive_pdo_layout(3, true, 1, 100));
  EXPECT_EQ(after.target, (co::PdoField{0, 4}));
  EXPECT_EQ(after.control_cyclic, (co::PdoField{4, 2}));
  EXPECT_EQ(after.actual, (co::PdoField{0, 4}));
  EXPECT_EQ(after.status_cyclic, (co::PdoField{4, 2}));
  EXPECT_EQ(after.rpdo_len, 6);
  EXPECT_FALSE(after.control_event.mapped());

  const co::DrivePdoLayout l = co::make_drive_pdo_layout(3, true, 1, 100, true);
  ASSERT_EQ(l.rpdo_cyclic.mapping.count, 2);
  EXPECT_EQ(l.rpdo_cyclic.mapping.entries[0].encoded(), 0x60400010U);
  EXPECT_EQ(l.rpdo_cyclic.mapping.entries[1].encoded(), 0x607A0020U);
  EXPECT_EQ(l.tpdo_cyclic.mapping.entries[0].encoded(), 0x60410010U);
  EXPECT_EQ(l.tpdo_cyclic.mapping.entries[1].encoded(), 0x60640020U);
  const co::DrivePdoOffsets first = co::compute_drive_pdo_offsets(l);
  EXPECT_EQ(first.control_cyclic, (co::PdoField{0, 2}));
  EXPECT_EQ(first.target, (co::PdoField{2, 4}));
  EXPECT_EQ(first.status_cyclic, (co::PdoField{0, 2}));
  EXPECT_EQ(first.actual, (co::PdoField{2, 4}));
  EXPECT_EQ(first.tpdo_len, 6);
  expect_field_matches_mapping(l.rpdo_cyclic.mapping, co::od::kTargetPosition, first.target,
                               0x01020304U);
  expect_field_matches_mapping(l.tpdo_cyclic.mapping, co::od::kStatusword, first.status_cyclic,
                               0x1237U);
}

TEST(PdoOffsets, SharedFdRpdoPutsEachTargetAtItsSlot) {
  for (int slot = 0; slot < 3; ++slot) {
    co::DrivePdoLayout l = co::make_drive_pdo_layout(2, false, 1, 100);
    co::make_shared_fd_rpdo(l, 0x201, slot, 3);
    const co::DrivePdoOffsets o = co::compute_drive_pdo_offsets(l);
    EXPECT_EQ(o.target, (co::PdoField{static_cast<std::uint8_t>(4 * slot), 4})) << "slot " << slot;
    EXPECT_EQ(o.rpdo_len, 12);
    expect_field_matches_mapping(l.rpdo_cyclic.mapping, co::od::kTargetPosition, o.target,
                                 0xCAFEF00DU);
  }
}

TEST(PdoOffsets, FieldsOffAByteBoundaryOrMissingAreNotMapped) {
  co::PdoMapping m{};
  ASSERT_TRUE(m.add({0x2000, 1, 4}));
  ASSERT_TRUE(m.add({co::od::kControlword, 0, 16}));
  ASSERT_TRUE(m.add({0x2000, 2, 4}));
  ASSERT_TRUE(m.add({co::od::kTargetPosition, 0, 32}));
  EXPECT_FALSE(co::find_pdo_field(m, co::od::kControlword).mapped()) << "starts at bit 4";
  EXPECT_EQ(co::find_pdo_field(m, co::od::kTargetPosition), (co::PdoField{3, 4}));
  EXPECT_FALSE(co::find_pdo_field(m, co::od::kPositionActual).mapped());
  CanFrame f{};
  f.len = 2;
  std::uint32_t out = 7;
  EXPECT_FALSE(co::put_pdo_field(f, co::PdoField{}, 1));
  EXPECT_FALSE(co::get_pdo_field(f, co::PdoField{1, 2}, out)) << "bytes 1-2 lie past len 2";
  EXPECT_EQ(out, 7U);
}

TEST(PdoOffsets, ControlFirstNeedsCyclicControl) {
  co::DriveSystemConfig cfg = teleop::test::six_drive_config();
  cfg.control_status_first = true;
  try {
    co::require_valid(cfg);
    FAIL() << "accepted control_status_first with event-driven controlword";
  } catch (const co::DriveConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("needs control_status_cyclic: true"), std::string::npos)
        << e.what();
  }
}

TEST(PdoMappingEndToEnd, ControlwordFirstMappingDrivesTheEmulator) {
  DriveRig rig(control_first_config());
  rig.bring_up();
  // The drives were configured with controlword first, then target position (statusword first,
  // then position actual in the TPDO).
  for (std::uint8_t node = 1; node <= 6; ++node) {
    auto& od = rig.drives.drive(node)->od();
    ASSERT_EQ(od.get(co::od::kRpdoMap, 0), 2U) << "node " << int{node};
    EXPECT_EQ(od.get(co::od::kRpdoMap, 1), 0x60400010U) << "node " << int{node};
    EXPECT_EQ(od.get(co::od::kRpdoMap, 2), 0x607A0020U) << "node " << int{node};
    EXPECT_EQ(od.get(co::od::kTpdoMap, 1), 0x60410010U) << "node " << int{node};
    EXPECT_EQ(od.get(co::od::kTpdoMap, 2), 0x60640020U) << "node " << int{node};
  }
  std::array<double, 6> target{};
  for (std::size_t j = 0; j < 6; ++j) {
    target[j] = rig.system->commanded_positions()[j] + 0.02 * static_cast<double>(j + 1);
  }
  (void)rig.next_cycle();
  (void)rig.tap(0);
  ASSERT_EQ(rig.system->write_commands(target), 0);
  (void)rig.next_cycle();
  int rpdos = 0;
  for (const CanFrame& f : rig.tap(0)) {
    if (f.id < 0x201U || f.id > 0x203U) {
      continue;
    }
    ++rpdos;
    const int joint = static_cast<int>(f.id - 0x201U);
    ASSERT_EQ(f.len, 6);
    std::uint16_t cw = 0;
    std::int32_t counts = 0;
    ASSERT_TRUE(teleop::hal::can_get_le(f, 0, cw));
    ASSERT_TRUE(teleop::hal::can_get_le(f, 2, counts));
    EXPECT_EQ(cw, co::controlword::kEnableOperation) << "joint " << joint;
    EXPECT_EQ(counts, rig.system->joint_to_counts(joint, target[static_cast<std::size_t>(joint)]))
        << "joint " << joint;
  }
  EXPECT_EQ(rpdos, 3);

  std::uint64_t allocations = 0;
  for (int k = 0; k < 300; ++k) {
    rig.next_cycle_ns += 1'000'000;
    rig.clock.sleep_until_ns(rig.next_cycle_ns);
    teleop::test::AllocationScope scope;
    const auto& fb = rig.system->read_feedback();
    const bool clean = fb.faults.empty();
    (void)rig.system->write_commands(target);
    allocations += scope.allocations();
    ASSERT_TRUE(clean) << "cycle " << k << ": " << rig.system->describe(fb.faults.items[0]);
  }
  EXPECT_EQ(allocations, 0U);
  const auto& fb = rig.next_cycle();
  EXPECT_TRUE(fb.all_operation_enabled) << "the statusword is read from byte 0";
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_NEAR(fb.positions[j], target[j], 2e-4) << "joint " << j;
    const auto node = static_cast<std::uint8_t>(j + 1);
    EXPECT_EQ(rig.drives.drive(node)->target(),
              rig.system->joint_to_counts(static_cast<int>(j), target[j]))
        << "the emulator decoded the target from bytes 2-5, joint " << j;
    EXPECT_EQ(fb.drives[j].statusword, rig.drives.drive(node)->statusword()) << "joint " << j;
  }
}

TEST(PdoMappingEndToEnd, QuickStopGoesOutInTheControlwordFirstRpdo) {
  DriveRig rig(control_first_config());
  rig.bring_up();
  (void)rig.next_cycle();
  rig.system->request_quick_stop();
  (void)rig.system->write_commands(rig.system->commanded_positions());
  for (int k = 0; k < 20; ++k) {
    (void)rig.next_cycle();
    (void)rig.system->write_commands(rig.system->commanded_positions());
  }
  const auto& fb = rig.next_cycle();
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(fb.drives[j].state, co::Cia402State::kQuickStopActive) << "joint " << j;
  }
}
