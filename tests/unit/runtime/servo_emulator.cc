#include "servo_emulator.h"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <stdexcept>

namespace amc::rt::test {

std::uint16_t crc_long_division(const std::vector<std::uint8_t>& m) {
  std::uint32_t r = 0;
  auto feed = [&](std::uint8_t byte) {
    for (int b = 7; b >= 0; --b) {
      r = (r << 1) | ((byte >> b) & 1u);
      if (r & 0x10000u) r ^= 0x18005u;  // x^16 + x^15 + x^2 + 1
    }
  };
  for (std::uint8_t byte : m) feed(byte);
  feed(0);
  feed(0);
  return static_cast<std::uint16_t>(r);
}

namespace {

// FF FF FD inside instruction and parameters: the sender adds FD.
std::vector<std::uint8_t> stuff(const std::vector<std::uint8_t>& body) {
  std::vector<std::uint8_t> out;
  for (std::uint8_t b : body) {
    out.push_back(b);
    const std::size_t n = out.size();
    if (n >= 3 && out[n - 1] == 0xFD && out[n - 2] == 0xFF && out[n - 3] == 0xFF) out.push_back(0xFD);
  }
  return out;
}

std::vector<std::uint8_t> unstuff(const std::vector<std::uint8_t>& body) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < body.size(); ++i) {
    out.push_back(body[i]);
    const std::size_t n = out.size();
    if (n >= 3 && out[n - 1] == 0xFD && out[n - 2] == 0xFF && out[n - 3] == 0xFF && i + 1 < body.size() &&
        body[i + 1] == 0xFD)
      ++i;  // the stuffed FD
  }
  return out;
}

std::vector<std::uint8_t> frame(std::uint8_t id, const std::vector<std::uint8_t>& stuffed_body, bool bad_crc) {
  std::vector<std::uint8_t> p = {0xFF, 0xFF, 0xFD, 0x00, id};
  const std::size_t len = stuffed_body.size() + 2;
  p.push_back(static_cast<std::uint8_t>(len & 0xFF));
  p.push_back(static_cast<std::uint8_t>(len >> 8));
  p.insert(p.end(), stuffed_body.begin(), stuffed_body.end());
  std::uint16_t c = crc_long_division(p);
  if (bad_crc) c ^= 0x0100;
  p.push_back(static_cast<std::uint8_t>(c & 0xFF));
  p.push_back(static_cast<std::uint8_t>(c >> 8));
  return p;
}

}  // namespace

std::vector<std::uint8_t> encode_packet(std::uint8_t id, std::uint8_t instruction,
                                        const std::vector<std::uint8_t>& params) {
  std::vector<std::uint8_t> body = {instruction};
  body.insert(body.end(), params.begin(), params.end());
  return frame(id, stuff(body), false);
}

ServoEmulator::ServoEmulator(std::vector<std::uint8_t> ids) : ids_(std::move(ids)) {
  master_ = posix_openpt(O_RDWR | O_NOCTTY);
  if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0) throw std::runtime_error("no pseudo-terminal");
  port_ = ptsname(master_);
  // Keep a slave descriptor open so that the master never sees a hang-up between the back-end's opens;
  // raw from the start, so the line discipline neither echoes nor translates.
  slave_ = ::open(port_.c_str(), O_RDWR | O_NOCTTY);
  termios t;
  tcgetattr(slave_, &t);
  cfmakeraw(&t);
  tcsetattr(slave_, TCSANOW, &t);
  for (std::uint8_t id : ids_) tables_[id] = std::vector<std::uint8_t>(256, 0);
  thread_ = std::thread([this] { run(); });
}

ServoEmulator::~ServoEmulator() {
  stop_ = true;
  thread_.join();
  ::close(slave_);
  ::close(master_);
}

void ServoEmulator::set_table(std::uint8_t id, std::uint16_t addr, const std::vector<std::uint8_t>& bytes) {
  std::lock_guard<std::mutex> l(mu_);
  for (std::size_t i = 0; i < bytes.size(); ++i) tables_[id][addr + i] = bytes[i];
}

std::vector<std::uint8_t> ServoEmulator::table(std::uint8_t id, std::uint16_t addr, std::size_t n) {
  std::lock_guard<std::mutex> l(mu_);
  return std::vector<std::uint8_t>(tables_[id].begin() + addr, tables_[id].begin() + addr + static_cast<long>(n));
}

void ServoEmulator::set_faults(std::uint8_t id, ServoFaults f) {
  std::lock_guard<std::mutex> l(mu_);
  faults_[id] = f;
}

std::vector<ServoEmulator::Received> ServoEmulator::received() {
  std::lock_guard<std::mutex> l(mu_);
  return received_;
}

void ServoEmulator::reply(std::uint8_t id, const std::vector<std::uint8_t>& data) {
  const ServoFaults f = faults_[id];
  if (f.silent) return;
  std::vector<std::uint8_t> body = {0x55, f.error};
  body.insert(body.end(), data.begin(), data.end());
  std::vector<std::uint8_t> p = frame(id, stuff(body), f.bad_crc);
  if (f.stray_byte) p.insert(p.begin(), 0x00);
  if (::write(master_, p.data(), p.size()) != static_cast<ssize_t>(p.size())) bad_++;
}

void ServoEmulator::handle(const Received& r) {
  std::lock_guard<std::mutex> l(mu_);
  received_.push_back(r);
  const auto& q = r.params;
  auto u16 = [&](std::size_t o) { return static_cast<std::uint16_t>(q[o] | (q[o + 1] << 8)); };
  if (r.instruction == 0x83 && r.id == 0xFE && q.size() >= 4) {  // sync write
    const std::uint16_t addr = u16(0), len = u16(2);
    for (std::size_t o = 4; o + 1 + len <= q.size(); o += 1u + len)
      if (tables_.count(q[o]))
        for (std::size_t k = 0; k < len; ++k) tables_[q[o]][addr + k] = q[o + 1 + k];
  } else if (r.instruction == 0x82 && r.id == 0xFE && q.size() >= 4) {  // sync read: replies in the listed order
    const std::uint16_t addr = u16(0), len = u16(2);
    for (std::size_t o = 4; o < q.size(); ++o)
      if (tables_.count(q[o]))
        reply(q[o], std::vector<std::uint8_t>(tables_[q[o]].begin() + addr, tables_[q[o]].begin() + addr + len));
  } else if (r.instruction == 0x03 && tables_.count(r.id) && q.size() >= 2) {  // write
    for (std::size_t k = 2; k < q.size(); ++k) tables_[r.id][u16(0) + k - 2] = q[k];
    reply(r.id, {});
  }
}

void ServoEmulator::run() {
  std::vector<std::uint8_t> buf;
  while (!stop_) {
    pollfd pf = {master_, POLLIN, 0};
    if (poll(&pf, 1, 5) <= 0) continue;
    std::uint8_t tmp[256];
    const ssize_t n = ::read(master_, tmp, sizeof tmp);
    if (n <= 0) continue;
    buf.insert(buf.end(), tmp, tmp + n);
    for (;;) {
      std::size_t h = 0;
      while (h + 4 <= buf.size() && !(buf[h] == 0xFF && buf[h + 1] == 0xFF && buf[h + 2] == 0xFD && buf[h + 3] == 0))
        ++h;
      if (h) {
        bad_ += static_cast<long>(h);  // the back-end never sends bytes outside a packet
        buf.erase(buf.begin(), buf.begin() + static_cast<long>(h));
      }
      if (buf.size() < 7) break;
      const std::size_t len = buf[5] | (buf[6] << 8), total = 7 + len;
      if (buf.size() < total) break;
      std::vector<std::uint8_t> p(buf.begin(), buf.begin() + static_cast<long>(total));
      buf.erase(buf.begin(), buf.begin() + static_cast<long>(total));
      const std::uint16_t c = static_cast<std::uint16_t>(p[total - 2] | (p[total - 1] << 8));
      if (crc_long_division(std::vector<std::uint8_t>(p.begin(), p.end() - 2)) != c) {
        ++bad_;
        continue;
      }
      const std::vector<std::uint8_t> body = unstuff(std::vector<std::uint8_t>(p.begin() + 7, p.end() - 2));
      handle({p[4], body[0], std::vector<std::uint8_t>(body.begin() + 1, body.end())});
    }
  }
}

}  // namespace amc::rt::test
