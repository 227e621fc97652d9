#pragma once
// A fake hardware layer for tests of Flight: the platform hovering at 1 m with valid state at t_ns, the
// joints at the hold pose, every write accepted. Tests override what they examine (the RC switches, the
// reference, the excitation, the writes).
#include <cstdint>

#include "amc/runtime/flight.hpp"

namespace amc::rt::test {

class HoveringHal : public Hal {
 public:
  bool start() override { return true; }
  bool wait(int64_t&, int64_t&) override { return true; }
  void read_state(PlatformState& s) override {
    s.p_n[2] = -1.0;
    s.t_ns = t_ns;
    s.valid = true;
  }
  bool read_joints(JointState& j) override {
    j.valid = true;
    for (int i = 0; i < kNumJoints; ++i) j.q[i] = kHoldPose[i];
    return true;
  }
  bool write(const ActuatorCommand&) override { return true; }
  void stop() override {}
  int64_t t_ns = 0;  ///< the state's stamp: the test sets it each period
};

}  // namespace amc::rt::test
