# Paper Sec. 4.3, scenario 3 (Figs. 17-18): wall at +1.8 m, the end-effector reference 1 cm behind
# it; the planner flies the platform until the end effector is within 0.2 m of the wall, then the
# platform hovers and the arm extends. assumption: the stop is 0.15 m short of the target (within
# the paper's 0.2 m), so that the extended arm stays inside the platform's roll authority (contact.yaml).
# assumption: the target 5 mm behind the wall, not the paper's 1 cm, as in contact.yaml: with 1 cm
# (and either stop) the contact is lost after ~3 s of it (README).
name: approach-contact
description: approach a wall at 1.8 m, then extend the arm into contact (scenario 3)
duration: 30
initial: {position: [0, 0, -1], psi_deg: 0, q_deg: [0, 90, 0]}
approach: {target_n: [0, 1.805, -0.8], distance: 0.15}
wall: {y: 1.8}
