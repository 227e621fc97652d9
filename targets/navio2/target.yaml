# Target description: Emlid Navio2 on Raspberry Pi 3 (paper Section 4.1).
name: navio2
cpu: cortex-a53            # BCM2837, 1.2 GHz, run in 32-bit mode (armhf)
cpu_hz: 1.2e9
abi: arm-linux-gnueabihf
toolchain: toolchain.cmake
emulator: [qemu-arm, -L, /usr/arm-linux-gnueabihf]
control_rate_hz: 400       # assumption: the Navio2's usual control loop rate; the spec's implementation.rate_hz rules
numeric: float32           # the default numeric type of `amcgen generate` for this target
pwm_outputs: 14
imu: [MPU9250, LSM9DS1]
# The domain of the measurements and references (SI units). The fixed32 Q formats and the rounding
# bounds hold inside it; an input outside it sets AMC_STATUS_INPUT_OUT_OF_RANGE.
input_ranges:
  position_m: 16           # |p_n|, |p_d|, |p_e,d|: a motion-capture lab (assumption)
  velocity_mps: 10         # |v_b|, |v_d|, |pd_e,d|
  rate_radps: 10           # |w_b| (the MPU9250 gyro reads up to 35 rad/s; beyond 10 the hover model means little)
  yaw_rad: 6.3             # |psi|, |psi_d| (roll and pitch: +-pi)
  joint_margin_rad: 1.0    # q within [q_min - margin, q_max + margin]
  joint_rate_radps: 10     # |qd|, |qd_d|
  accel_mps2: 20           # |pdd_e,d|
# What the commands must resolve: a derived rounding bound above these fails the generation.
resolution:
  u_b: 2.0e-3              # one PWM microsecond of the 1000-2000 us ESC range on [-1, 1]
  tau_Nm: 4.0e-3           # the XH430's goal-current unit (2.69 mA) times its torque constant (~1.5 N m/A)
