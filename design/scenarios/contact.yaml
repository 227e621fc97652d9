# Paper Sec. 3.4.2, Fig. 9: hovering, the arm extends sideways (+y) into a wall of k = 10000 N/m
# that vanishes at 6 s. x and z of the end effector stay put. From q0 = [0, 90, 0] deg the arm hangs
# straight down (end effector at [0, 0, 0.39] m in the body frame); it swings out over 4 s to a
# point 5 mm behind the wall. The reference is an earth-frame target: the planner moves the arm's
# body-frame reference against the platform's drift (planner.h).
# assumption: wall 0.15 m to the side of the body origin. The identified roll authority of the whole
# vehicle (its roll inertia at q0, 0.132 kg m^2, x B_b(p, rol) = 1.10 N m at |u_rol| = 1) holds the
# extended arm's weight plus a steady push of at most ~2.0 N at this reach (`amcgen design`: "platform
# holds the arm and the steady contact force"; README).
# assumption: 5 mm behind the wall (K_P delta = 1.0 N steady push); with 1 cm the first impact is
# 13.6 N, beyond F_max = 5 N (README).
name: contact
description: arm extends sideways into a stiff wall that vanishes at 6 s
duration: 10
initial: {position: [0, 0, -1], psi_deg: 0, q_deg: [0, 90, 0]}
end_effector: {start_b: [0, 0, 0.39], target_b: [0, 0.155, 0.2], t_start: 1, t_ramp: 4}
wall: {y: 0.15, vanish_at: 6}
