# Target description: the development machine itself (x86-64 Linux), for equivalence tests without emulation.
name: host
cpu: native
cpu_hz: 0
abi: native
toolchain: null
emulator: null
control_rate_hz: 400
numeric: double
input_ranges:
  position_m: 16
  velocity_mps: 10
  rate_radps: 10
  yaw_rad: 6.3
  joint_margin_rad: 1.0
  joint_rate_radps: 10
  accel_mps2: 20
resolution:
  u_b: 2.0e-3
  tau_Nm: 4.0e-3
