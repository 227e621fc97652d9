// The Dynamixel Protocol 2.0 back-end (templates/runtime/dynamixel.*) against the ROBOTIS e-Manual's
// example packets and a servo emulator on a pseudo-terminal (servo_emulator.h): framing, byte stuffing,
// CRC, sync write of the goal currents, sync read of velocity and position, status errors and time-outs.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <random>
#include <vector>

#include "amc/runtime/dynamixel.hpp"
#include "servo_emulator.h"

namespace amc::rt {
namespace {

using Bytes = std::vector<std::uint8_t>;
using test::ServoEmulator;

Bytes build(std::uint8_t id, std::uint8_t inst, const Bytes& params) {
  std::uint8_t out[dxl::kMaxPacket];
  const size_t n = dxl::build_packet(id, inst, params.data(), params.size(), out, sizeof out);
  return Bytes(out, out + n);
}

TEST(DynamixelCrc, MatchesTheEManualsExamplePackets) {
  // Protocol 2.0 e-Manual: Ping ID 1, and Read of Present Position (132, 4 bytes) from ID 1.
  EXPECT_EQ(build(1, dxl::kPing, {}), (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x01, 0x19, 0x4E}));
  EXPECT_EQ(build(1, dxl::kRead, {0x84, 0x00, 0x04, 0x00}),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x07, 0x00, 0x02, 0x84, 0x00, 0x04, 0x00, 0x1D, 0x15}));
}

TEST(DynamixelCrc, AgreesWithLongDivisionOnRandomMessages) {
  std::mt19937 rng(3);
  for (int k = 0; k < 2000; ++k) {
    Bytes m(static_cast<std::size_t>(rng() % 40));
    for (auto& b : m) b = static_cast<std::uint8_t>(rng());
    ASSERT_EQ(dxl::crc16(0, m.data(), m.size()), test::crc_long_division(m));
  }
}

TEST(DynamixelPacket, StuffsTheHeaderPatternAndCountsItInTheLength) {
  const Bytes params = {0x10, 0xFF, 0xFF, 0xFD, 0x20};
  const Bytes p = build(7, dxl::kWrite, params);
  EXPECT_EQ(p, test::encode_packet(7, dxl::kWrite, params));  // the emulator's encoder
  // instruction + 5 parameters + 1 stuffed FD + CRC = 9
  EXPECT_EQ(p[5] | (p[6] << 8), 9);
  EXPECT_EQ((Bytes(p.begin() + 8, p.end() - 2)), (Bytes{0x10, 0xFF, 0xFF, 0xFD, 0xFD, 0x20}));
}

TEST(DynamixelPacket, AStatusIsParsedUnstuffedAndChecked) {
  // A status packet with data FF FF FD 01 (stuffed on the wire).
  Bytes wire = test::encode_packet(2, dxl::kStatus, {0x00, 0xFF, 0xFF, 0xFD, 0x01});
  dxl::Status s;
  ASSERT_EQ(dxl::parse_status(wire.data(), wire.size(), s), dxl::Rx::ok);
  EXPECT_EQ(s.id, 2);
  EXPECT_EQ((Bytes(s.data, s.data + s.n)), (Bytes{0xFF, 0xFF, 0xFD, 0x01}));
  Bytes bad = wire;
  bad[9] ^= 0x01;
  EXPECT_EQ(dxl::parse_status(bad.data(), bad.size(), s), dxl::Rx::bad_crc);
  Bytes err = test::encode_packet(2, dxl::kStatus, {0x84});  // hardware alert + data range error
  EXPECT_EQ(dxl::parse_status(err.data(), err.size(), s), dxl::Rx::servo_error);
  EXPECT_EQ(s.error, 0x84);
  Bytes shortp(wire.begin(), wire.end() - 1);
  EXPECT_EQ(dxl::parse_status(shortp.data(), shortp.size(), s), dxl::Rx::bad_packet);
}

TEST(DynamixelPacket, AParameterListTooLongIsRefused) {
  std::uint8_t out[16];
  const Bytes params(20, 0x11);
  EXPECT_EQ(dxl::build_packet(1, dxl::kWrite, params.data(), params.size(), out, sizeof out), 0u);
}

Bytes le32(std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  return {static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(u >> 8), static_cast<std::uint8_t>(u >> 16),
          static_cast<std::uint8_t>(u >> 24)};
}

class DynamixelBusTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(bus.open(emu.port().c_str(), 1000000)); }
  ServoEmulator emu{{1, 2, 3}};
  dxl::Bus bus;
  const std::uint8_t ids[3] = {1, 2, 3};
  // 200 ms: the emulator thread on a loaded CI machine, not the bus (the real one is kDxlTimeoutNs, 1.5 ms).
  static constexpr std::int64_t kTimeout = 200000000;
};

TEST_F(DynamixelBusTest, SyncWriteSetsEachServosGoalCurrentLittleEndian) {
  const std::int16_t cur[3] = {100, -648, 0x0201};
  ASSERT_TRUE(bus.sync_write_current(ids, cur, 3));
  for (int wait = 0; wait < 200 && emu.received().empty(); ++wait) usleep(1000);
  const auto r = emu.received();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].id, 0xFE);
  EXPECT_EQ(r[0].instruction, 0x83);
  EXPECT_EQ(r[0].params, (Bytes{102, 0, 2, 0, 1, 100, 0, 2, 0x78, 0xFD, 3, 0x01, 0x02}));
  EXPECT_EQ(emu.table(2, 102, 2), (Bytes{0x78, 0xFD}));
  EXPECT_EQ(emu.bad_packets(), 0);
}

TEST_F(DynamixelBusTest, SyncReadReturnsVelocityAndPositionOfEachServo) {
  emu.set_table(1, 128, le32(-17));
  emu.set_table(1, 132, le32(2048));
  emu.set_table(2, 128, le32(0x00FDFFFF));  // FF FF FD 00 in the data: stuffed on the wire
  emu.set_table(2, 132, le32(4095));
  emu.set_table(3, 128, le32(5));
  emu.set_table(3, 132, le32(-300));
  std::int32_t vel[3], pos[3];
  ASSERT_EQ(bus.sync_read_state(ids, 3, vel, pos, kTimeout), dxl::Rx::ok);
  EXPECT_EQ(vel[0], -17);
  EXPECT_EQ(pos[0], 2048);
  EXPECT_EQ(vel[1], 0x00FDFFFF);
  EXPECT_EQ(pos[1], 4095);
  EXPECT_EQ(vel[2], 5);
  EXPECT_EQ(pos[2], -300);
  const auto r = emu.received();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].instruction, 0x82);
  EXPECT_EQ(r[0].params, (Bytes{128, 0, 8, 0, 1, 2, 3}));
  EXPECT_EQ(bus.timeouts + bus.crc_errors + bus.servo_errors + bus.bad_packets, 0);
}

TEST_F(DynamixelBusTest, ABadCrcIsRejectedAndCounted) {
  emu.set_faults(2, {false, true, false, 0});
  std::int32_t vel[3], pos[3];
  EXPECT_EQ(bus.sync_read_state(ids, 3, vel, pos, kTimeout), dxl::Rx::bad_crc);
  EXPECT_EQ(bus.crc_errors, 1);
}

TEST_F(DynamixelBusTest, AServoErrorIsReportedWithItsErrorByte) {
  emu.set_faults(3, {false, false, false, 0x84});
  std::int32_t vel[3], pos[3];
  EXPECT_EQ(bus.sync_read_state(ids, 3, vel, pos, kTimeout), dxl::Rx::servo_error);
  EXPECT_EQ(bus.servo_errors, 1);
  EXPECT_EQ(bus.last_servo_error, 0x84);
}

TEST_F(DynamixelBusTest, ASilentServoTimesOutWithoutCostingTheOthersTheirReading) {
  emu.set_faults(1, {true, false, false, 0});
  emu.set_table(2, 132, le32(777));
  emu.set_table(3, 132, le32(888));
  std::int32_t vel[3] = {0, 0, 0}, pos[3] = {0, 0, 0};
  EXPECT_EQ(bus.sync_read_state(ids, 3, vel, pos, kTimeout), dxl::Rx::timeout);
  EXPECT_EQ(bus.timeouts, 1);
  EXPECT_EQ(pos[1], 777);
  EXPECT_EQ(pos[2], 888);
}

TEST_F(DynamixelBusTest, NoAnswerTimesOutWithinOneTimeout) {
  for (std::uint8_t id : ids) emu.set_faults(id, {true, false, false, 0});
  std::int32_t vel[3], pos[3];
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(bus.sync_read_state(ids, 3, vel, pos, kTimeout), dxl::Rx::timeout);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(bus.timeouts, 1);  // the read stops at the first silence: one time-out, not three
  EXPECT_GE(dt, static_cast<double>(kTimeout) * 1e-9);
  EXPECT_LT(dt, 2.0 * static_cast<double>(kTimeout) * 1e-9);
}

TEST_F(DynamixelBusTest, AStrayByteBeforeTheHeaderIsSkipped) {
  emu.set_faults(1, {false, false, true, 0});
  emu.set_table(1, 132, le32(1234));
  std::int32_t vel[3], pos[3];
  ASSERT_EQ(bus.sync_read_state(ids, 3, vel, pos, kTimeout), dxl::Rx::ok);
  EXPECT_EQ(pos[0], 1234);
}

TEST_F(DynamixelBusTest, WriteWaitsForTheStatus) {
  const std::uint8_t mode = dxl::kCurrentControlMode;
  EXPECT_EQ(bus.write(2, dxl::kOperatingMode, &mode, 1, kTimeout), dxl::Rx::ok);
  EXPECT_EQ(emu.table(2, dxl::kOperatingMode, 1), (Bytes{0}));
  const std::uint8_t on = 1;
  EXPECT_EQ(bus.write(2, dxl::kTorqueEnable, &on, 1, kTimeout), dxl::Rx::ok);
  EXPECT_EQ(emu.table(2, dxl::kTorqueEnable, 1), (Bytes{1}));
  EXPECT_EQ(bus.write(9, dxl::kTorqueEnable, &on, 1, 2000000), dxl::Rx::timeout);  // no servo 9
}

TEST(DynamixelBus, AMissingPortFails) {
  dxl::Bus bus;
  EXPECT_FALSE(bus.open("/nonexistent/ttyUSB9", 1000000));
  EXPECT_FALSE(bus.open("/dev/null", 1000000));  // not a serial port
  EXPECT_FALSE(bus.open("/dev/null", 12345));    // no such baud rate
}

}  // namespace
}  // namespace amc::rt
