# tests/cli/identify.sh: sweeps for the identified plant of eq. (4): design/scenarios/sweep.yaml made
# short for CI (0.2-15 rad/s; per channel two lead periods, 63 s, and a 22 s rise) and 1.5 times as
# strong, which the shorter record needs for the coherence of the slow responses.
name: sweep_linear
duration: 345
initial: {position: [0, 0, -1], psi_deg: 0, q_deg: [0, 90, 0]}
sweep: {channels: [alt, rol, pit, yaw], omega_rad_s: [0.2, 15], duration: 85, amplitude: 0.15, start: 2, gap: 1}
noise: {seed: 1, position_sd: 0.002, attitude_sd_deg: 0.1, rate_sd_deg: 0.5, velocity_sd: 0.01, joint_sd_deg: 0.1}
