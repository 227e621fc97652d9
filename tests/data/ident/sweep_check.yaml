# tests/cli/identify.sh: a shorter sweep in another order with other noise, for the time-domain check
# on a log the fit has not seen.
name: sweep_check
duration: 85
initial: {position: [0, 0, -1], psi_deg: 0, q_deg: [0, 90, 0]}
sweep: {channels: [yaw, pit, rol, alt], omega_rad_s: [1, 15], duration: 20, amplitude: 0.1, start: 2, gap: 1}
noise: {seed: 2, position_sd: 0.002, attitude_sd_deg: 0.1, rate_sd_deg: 0.5, velocity_sd: 0.01, joint_sd_deg: 0.1}
