# The Navio2 flight application's hardware (templates/runtime/, gen/codegen/runtime_target.h).
# Units: pulses in microseconds, periods in nanoseconds (the kernel's sysfs PWM unit), currents in the
# XH430's goal-current units of 2.69 mA. Every value here is laid out by the templates, none is in them.
loop:
  priority: 80               # SCHED_FIFO priority when permitted (1-99)
  cpu: 3                     # CPU affinity (-1: none); core 3 of the Pi 3, away from the kernel's interrupts
  state_timeout_s: 0.025     # a platform state older than this is stale (10 periods; motion capture at 120-360 Hz)
  overrun_tolerance_s: 0.0005  # a wake-up this late past its deadline is a missed deadline
# The mixer of the paper's Section 2.1 from u_b = [u_alt, u_rol, u_pit, u_yaw] (deviations from trim, [-1, 1])
# to the actuators' normalised commands: rotors r in [0, 1] (0: the ESC's minimum pulse), rudders s in
# [-1, 1] (0: centred). command = trim + M u_b, clipped to the channel's range.
# Collective thrust on all rotors; pitch from the front/rear rotor-speed difference (front up: nose up,
# theta > 0); yaw from the upper/lower difference in each duct (assumption: the upper rotors turn
# counter-clockwise seen from above, so speeding them up yaws the body clockwise, psi > 0); roll from
# the two rudders deflected together (their side force acts below the centre of gravity).
# assumption: the gains share the rotors' range so that full collective plus full pitch and yaw stays
# at most 0.05 beyond it; the identified B_b of eq. (4) absorbs the scale.
mixer:
  outputs:
    - {name: rotor_front_upper, kind: esc,   channel: 0, trim: 0.55, min: 0.0, max: 1.0, u: [0.30, 0.0,  0.10,  0.10]}
    - {name: rotor_front_lower, kind: esc,   channel: 1, trim: 0.55, min: 0.0, max: 1.0, u: [0.30, 0.0,  0.10, -0.10]}
    - {name: rotor_rear_upper,  kind: esc,   channel: 2, trim: 0.55, min: 0.0, max: 1.0, u: [0.30, 0.0, -0.10,  0.10]}
    - {name: rotor_rear_lower,  kind: esc,   channel: 3, trim: 0.55, min: 0.0, max: 1.0, u: [0.30, 0.0, -0.10, -0.10]}
    - {name: rudder_front,      kind: servo, channel: 4, trim: 0.0, min: -1.0, max: 1.0, u: [0.0,  1.0,  0.0,   0.0]}
    - {name: rudder_rear,       kind: servo, channel: 5, trim: 0.0, min: -1.0, max: 1.0, u: [0.0,  1.0,  0.0,   0.0]}
# The kernel's sysfs PWM (Navio2 RCIO): /sys/class/pwm/pwmchip0/{export, pwmN/period, pwmN/duty_cycle, pwmN/enable}.
pwm:
  chip: /sys/class/pwm/pwmchip0
  esc:   {period_ns: 2500000, min_us: 1000, max_us: 2000, disarmed_us: 900, idle: 0.08}  # 400 Hz; idle: r while armed and safe
  servo: {period_ns: 20000000, min_us: 1100, max_us: 1900}                                 # 50 Hz (KST X20)
# The Navio2 RCIO's RC input, /sys/kernel/rcio/rcin/chN (pulse in us).
rc:
  dir: /sys/kernel/rcio/rcin
  arm_channel: 4             # > 1700 us: armed
  mode_channel: 5            # > 1500 us: the adaptive loop, else the basic one
  arm_threshold_us: 1700
  mode_threshold_us: 1500
  valid_us: [800, 2200]      # a pulse outside is no signal: disarmed
# The three Dynamixel XH430-W350 joint servos in current control (Protocol 2.0, e-Manual control table).
dynamixel:
  port: /dev/ttyUSB0         # the U2D2 adapter
  baud: 1000000
  ids: [1, 2, 3]
  timeout_s: 0.0015          # per status packet; a 3-servo sync read at 1 Mbit/s takes ~0.3 ms
  current_unit_A: 0.00269    # goal current unit
  torque_constant_NmpA: 1.5  # assumption (target.yaml resolution.tau_Nm)
  current_limit: [648, 648, 648]   # goal-current units (1.74 A, the XH430-W350's limit)
  position_unit_rad: 0.00153398078788564   # 2 pi / 4096
  velocity_unit_radps: 0.0239808239224     # 0.229 rpm
  zero_position: [2048, 2048, 2048]        # the raw position at q = 0
  sign: [1, 1, 1]
  hold_pose_rad: [0.0, 1.5707963267948966, 0.0]   # the hanging pose q0 = [0, 90, 0] deg
  hold_kp: [4.0, 6.0, 4.0]   # N m / rad: the safe state's joint PD to the hold pose (assumption)
  hold_kd: [0.2, 0.3, 0.2]   # N m s / rad
# The platform state from the motion capture or estimator (the packet layout in include/amc/runtime/state_udp.hpp).
state_udp:
  port: 14650
