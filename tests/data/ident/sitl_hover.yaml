# tests/cli/sitl.sh: the host's side of the sweeps flown by the application's on-board mission (amcgen sitl
# --mission tests/data/ident/sitl_sweep.mission): the nonlinear plant with the spec's arm at 1 m, and the
# sensor noise of design/scenarios/sweep.yaml; the reference and the chirps are the application's. The
# duration is the mission's, 80.5 s, and a period to spare.
name: sitl_hover
duration: 80.6
initial: {position: [0, 0, -1], psi_deg: 0, q_deg: [0, 90, 0]}
noise: {seed: 1, position_sd: 0.002, attitude_sd_deg: 0.1, rate_sd_deg: 0.5, velocity_sd: 0.01, joint_sd_deg: 0.1}
