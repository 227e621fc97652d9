# tests/cli/identify.sh: sweeps for the nonlinear coupled plant, 0.5-15 rad/s, 40 s per channel.
name: sweep_nonlinear
duration: 165
initial: {position: [0, 0, -1], psi_deg: 0, q_deg: [0, 90, 0]}
sweep: {channels: [alt, rol, pit, yaw], omega_rad_s: [0.5, 15], duration: 40, amplitude: 0.1, start: 2, gap: 1}
noise: {seed: 1, position_sd: 0.002, attitude_sd_deg: 0.1, rate_sd_deg: 0.5, velocity_sd: 0.01, joint_sd_deg: 0.1}
