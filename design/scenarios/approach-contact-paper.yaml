# Paper Sec. 4.3, scenario 3 (Figs. 17-18) at the paper's own geometry: the wall at +1.8 m, the
# end-effector reference 1 cm behind it, the platform stopping 0.2 m short of the target. In this model
# the contact is not held: `amcgen contact SPEC --scenario approach-contact-paper` finds that the steady
# push needs 0.725 of the roll input's range, beyond the platform-hold limit of 0.6, and the flight loses
# the contact at 23.1 s after 18 impacts (first 38 N). approach-contact.yaml is the eased geometry (README).
name: approach-contact-paper
description: scenario 3 at the paper's geometry (reference 1 cm behind the wall, stop 0.2 m short)
duration: 45
initial: {position: [0, 0, -1], psi_deg: 0, q_deg: [0, 90, 0]}
approach: {target_n: [0, 1.81, -0.8], distance: 0.2}
wall: {y: 1.8}
