#pragma once
// Dynamixel XH430 servos on a pseudo-terminal, for the tests of the Protocol 2.0 back-end: a thread on the
// master side parses instruction packets with its own decoder (header, length, byte stuffing and a CRC
// computed by long division of the augmented message, independent of the back-end's), keeps each
// servo's control table, and answers sync reads and writes with status packets. Faults on demand: a
// servo that stays silent, answers with a wrong CRC or with an error byte, or a stray byte before a reply.
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace amc::rt::test {

/// CRC-16/IBM (0x8005, initial 0, MSB first) as the remainder of m(x) x^16 divided by x^16 + x^15 + x^2 + 1.
std::uint16_t crc_long_division(const std::vector<std::uint8_t>& m);

/// A packet as on the wire: header, id, length, instruction, stuffed parameters, CRC (the emulator's encoder).
std::vector<std::uint8_t> encode_packet(std::uint8_t id, std::uint8_t instruction,
                                        const std::vector<std::uint8_t>& params);

struct ServoFaults {
  bool silent = false, bad_crc = false, stray_byte = false;
  std::uint8_t error = 0;
};

class ServoEmulator {
 public:
  explicit ServoEmulator(std::vector<std::uint8_t> ids);
  ~ServoEmulator();
  const std::string& port() const { return port_; }

  void set_table(std::uint8_t id, std::uint16_t addr, const std::vector<std::uint8_t>& bytes);
  std::vector<std::uint8_t> table(std::uint8_t id, std::uint16_t addr, std::size_t n);
  void set_faults(std::uint8_t id, ServoFaults f);

  /// Every instruction packet received (unstuffed: id, instruction, parameters).
  struct Received {
    std::uint8_t id, instruction;
    std::vector<std::uint8_t> params;
  };
  std::vector<Received> received();
  long bad_packets() const { return bad_.load(); }

 private:
  void run();
  void handle(const Received& r);
  void reply(std::uint8_t id, const std::vector<std::uint8_t>& data);
  int master_ = -1, slave_ = -1;
  std::string port_;
  std::vector<std::uint8_t> ids_;
  std::map<std::uint8_t, std::vector<std::uint8_t>> tables_;
  std::map<std::uint8_t, ServoFaults> faults_;
  std::vector<Received> received_;
  std::mutex mu_;
  std::atomic<bool> stop_{false};
  std::atomic<long> bad_{0};
  std::thread thread_;
};

}  // namespace amc::rt::test
