# Re-identification of the hover model (paper Sec. 2.2, eq. (5); `amcgen identify`): while the basic
# controller holds hover at 1 m with the arm hanging still, a chirp is added to each input of u_b in
# turn, as pilots fly frequency sweeps on a stabilised vehicle (Tischler & Remple Ch. 5; sweep.h).
# assumption: 0.1-15 rad/s spans the hover model's modes (the slowest, u' = -0.0876 u, to the
# attitude loop's ~10 rad/s); two lead periods at 0.1 rad/s (126 s) and a 114 s logarithmic rise per
# channel; amplitude 0.1 of full deflection on alt, rol and pit keeps |u_b| well inside [-1, 1] with
# the controller's own command; 0.3 on yaw, the weakest-coupled axis (B(r,yaw) = 3.4 against 8-21
# for the others), so that the heave response to the yaw rate, A(w,r), is coherent over 0.1-1.7 rad/s
# (with 0.1 it reaches coherence 0.6 at a few points only, and the fit cannot determine it); the
# noise of scenario 1 (hover-random) so the loop is excited as in flight.
name: sweep
description: hover at 1 m, frequency sweeps on alt, rol, pit, yaw in turn (re-identification)
duration: 990
initial: {position: [0, 0, -1], psi_deg: 0, q_deg: [0, 90, 0]}
sweep: {channels: [alt, rol, pit, yaw], omega_rad_s: [0.1, 15], duration: 240, amplitude: [0.1, 0.1, 0.1, 0.3], start: 5, gap: 5}
noise: {seed: 1, position_sd: 0.002, attitude_sd_deg: 0.1, rate_sd_deg: 0.5, velocity_sd: 0.01, joint_sd_deg: 0.1}
