// The sysfs PWM back-end (templates/runtime/pwm_sysfs.*) against a fake sysfs tree in a temporary folder:
// a recording SysfsIo plays the kernel (an export creates pwmN/ with its files) and writes through to the
// real files, so both the order of the writes and the files' final contents are checked, in the kernel's
// units (ns).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include "amc/runtime/mixer.hpp"
#include "amc/runtime/pwm_sysfs.hpp"

namespace amc::rt {
namespace {

namespace fs = std::filesystem;

struct Write {
  std::string file;  // relative to the chip
  std::string text;
};

class FakeKernel : public SysfsIo {
 public:
  explicit FakeKernel(fs::path chip, bool create_on_export = true)
      : chip_(std::move(chip)), create_(create_on_export) {}
  int open_write(const char* path) override {
    const int fd = SysfsIo::open_write(path);
    if (fd >= 0) names_[fd] = fs::relative(path, chip_).string();
    return fd;
  }
  bool write_at(int fd, const char* text, size_t n) override {
    writes.push_back({names_[fd], std::string(text, n)});
    // A shorter value than the last must not leave its tail behind: truncate, as sysfs stores a value.
    if (ftruncate(fd, 0) != 0) return false;
    const bool ok = SysfsIo::write_at(fd, text, n);
    if (names_[fd] == "export" && create_) {
      const fs::path d = chip_ / ("pwm" + std::string(text, n - 1));
      fs::create_directory(d);
      for (const char* f : {"period", "duty_cycle", "enable"}) std::ofstream(d / f).put('0');
    }
    return ok;
  }
  void sleep_ms(int) override { ++sleeps; }
  std::vector<Write> writes;
  int sleeps = 0;

 private:
  fs::path chip_;
  bool create_;
  std::map<int, std::string> names_;
};

class SysfsPwmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    chip = fs::temp_directory_path() / ("amc_pwm_test_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(chip);
    fs::create_directories(chip);
    std::ofstream(chip / "export").put('\n');
    std::ofstream(chip / "npwm") << "14\n";
  }
  void TearDown() override { fs::remove_all(chip); }
  std::string read(const std::string& rel) {
    std::ifstream f(chip / rel);
    std::string s;
    std::getline(f, s);
    return s;
  }
  fs::path chip;
};

std::string ns(double us) { return std::to_string(static_cast<long long>(us * 1000.0 + 0.5)) + "\n"; }

TEST_F(SysfsPwmTest, StartExportsThenWritesPeriodDutyEnableInOrderInNanoseconds) {
  FakeKernel k(chip);
  SysfsPwm pwm(chip.c_str(), &k);
  ASSERT_TRUE(pwm.start());
  std::vector<Write> want;
  for (int i = 0; i < kNumOutputs; ++i) {
    const std::string ch = std::to_string(kMixer[i].channel), d = "pwm" + ch + "/";
    const long long period = kMixer[i].esc ? kEscPeriodNs : kServoPeriodNs;
    const double first = kMixer[i].esc ? kEscDisarmedUs : 0.5 * (kServoMinUs + kServoMaxUs);
    want.push_back({"export", ch + "\n"});
    want.push_back({d + "period", std::to_string(period) + "\n"});
    want.push_back({d + "duty_cycle", ns(first)});
    want.push_back({d + "enable", "1\n"});
  }
  ASSERT_EQ(k.writes.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(k.writes[i].file, want[i].file) << "write " << i;
    EXPECT_EQ(k.writes[i].text, want[i].text) << "write " << i << " to " << want[i].file;
  }
  // The ESCs at 400 Hz (2.5 ms), the servos at 50 Hz (20 ms): the tree holds what was written.
  for (int i = 0; i < kNumOutputs; ++i) {
    const std::string d = "pwm" + std::to_string(kMixer[i].channel) + "/";
    EXPECT_EQ(read(d + "period"), std::to_string(kMixer[i].esc ? 2500000 : 20000000));
    EXPECT_EQ(read(d + "enable"), "1");
  }
}

TEST_F(SysfsPwmTest, AnExportedChannelIsNotExportedAgain) {
  fs::create_directory(chip / "pwm0");
  for (const char* f : {"period", "duty_cycle", "enable"}) std::ofstream(chip / "pwm0" / f).put('0');
  FakeKernel k(chip);
  SysfsPwm pwm(chip.c_str(), &k);
  ASSERT_TRUE(pwm.start());
  int exports = 0;
  for (const Write& w : k.writes)
    if (w.file == "export") {
      ++exports;
      EXPECT_NE(w.text, "0\n");
    }
  EXPECT_EQ(exports, kNumOutputs - 1);
}

TEST_F(SysfsPwmTest, EachPeriodWritesTheDutyCyclesOnly) {
  FakeKernel k(chip);
  SysfsPwm pwm(chip.c_str(), &k);
  ASSERT_TRUE(pwm.start());
  k.writes.clear();
  double u[4] = {0.2, -0.3, 0.1, 0.05}, c[kNumOutputs], p[kNumOutputs];
  mix(u, c);
  for (int i = 0; i < kNumOutputs; ++i) p[i] = pulse_us(i, c[i]);
  ASSERT_TRUE(pwm.set(p));
  ASSERT_EQ(k.writes.size(), static_cast<std::size_t>(kNumOutputs));
  for (int i = 0; i < kNumOutputs; ++i) {
    const std::string f = "pwm" + std::to_string(kMixer[i].channel) + "/duty_cycle";
    EXPECT_EQ(k.writes[static_cast<std::size_t>(i)].file, f);
    EXPECT_EQ(k.writes[static_cast<std::size_t>(i)].text, ns(p[i]));
    EXPECT_EQ(read(f) + "\n", ns(p[i]));
    // Inside the period: a pulse of 1-2 ms in a 2.5 ms or 20 ms period.
    EXPECT_LT(std::stoll(read(f)), kMixer[i].esc ? kEscPeriodNs : kServoPeriodNs);
  }
}

TEST_F(SysfsPwmTest, StopWritesTheSafePulsesThenDisables) {
  FakeKernel k(chip);
  SysfsPwm pwm(chip.c_str(), &k);
  ASSERT_TRUE(pwm.start());
  k.writes.clear();
  pwm.stop();
  ASSERT_EQ(k.writes.size(), static_cast<std::size_t>(2 * kNumOutputs));
  for (int i = 0; i < kNumOutputs; ++i) {
    const std::string d = "pwm" + std::to_string(kMixer[i].channel) + "/";
    EXPECT_EQ(k.writes[static_cast<std::size_t>(i)].file, d + "duty_cycle");
    const double safe = kMixer[i].esc ? kEscDisarmedUs : 0.5 * (kServoMinUs + kServoMaxUs);
    EXPECT_EQ(k.writes[static_cast<std::size_t>(i)].text, ns(safe));
    EXPECT_EQ(k.writes[static_cast<std::size_t>(kNumOutputs + i)].file, d + "enable");
    EXPECT_EQ(k.writes[static_cast<std::size_t>(kNumOutputs + i)].text, "0\n");
  }
}

TEST_F(SysfsPwmTest, AnExportThatCreatesNothingFailsAfterWaiting) {
  FakeKernel k(chip, false);
  SysfsPwm pwm(chip.c_str(), &k);
  EXPECT_FALSE(pwm.start());
  EXPECT_EQ(k.sleeps, 100);  // 1 s in 10 ms steps
  EXPECT_FALSE(pwm.set(std::vector<double>(kNumOutputs, 1500.0).data()));
}

TEST_F(SysfsPwmTest, AMissingChipFails) {
  SysfsPwm pwm((chip / "nonexistent").c_str());
  EXPECT_FALSE(pwm.start());
}

}  // namespace
}  // namespace amc::rt
