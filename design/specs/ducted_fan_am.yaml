# Design spec of the tandem ducted-fan aerial manipulator of the paper
# (shared/paper/000_512acb8920fb9a48.txt). Format: design/amcgen/spec.h.
# SI units; angles in degrees where the key ends in _deg. Every number is either published
# ("# paper: ...") or chosen here ("# assumption: <reason>").
name: ducted_fan_am

frames:
  earth: NED                 # paper: eq. (2), z_n down (hover reference z_b = -1 m, Sec. 4.2)
  body: FRD                  # paper: eq. (5) couples u' = -g theta, v' = +g phi
  gravity: 9.81              # assumption: standard gravity (eq. (5) identifies 9.801)

hover_model:                 # paper: eq. (4)-(5), identified at hover
  states: [u, v, w, p, q, r, phi, theta, psi]   # paper: eta_b = [v_b; omega_b; Phi_b]
  inputs: [alt, rol, pit, yaw]                  # paper: u_b, normalised to [-1, 1]
  # assumption: zeta_b = [v_b; psi] instead of the paper's [v_b; r]: with psi a state that the inner
  # loop regulates (A_bc Hurwitz), r has zero DC gain, so H_b(0) is singular and K_des of eq. (22)
  # does not exist; design/specs/paper_as_published.yaml keeps [u, v, w, r] and shows the verdict.
  outputs: [u, v, w, psi]    # assumption: see above
  A:                         # paper: eq. (5), A_b
    - [-0.0876,  0,       0,       0,       0,       0,       0,      -9.8010,  0]
    - [ 0,      -0.0876,  0,       0,       0,       0,       9.8010,  0,       0]
    - [-0.1178, -0.1172, -1.0415, -0.0012, -0.0209, -0.0509,  0,       0,       0]
    - [ 0,      -0.6801,  0,       0,       0,       0,       0,       0,       0]
    - [ 0.0940,  0,       0,       0,      -1.0699,  0.0132,  0,       0,       0]
    - [ 0,       0,       0,       0,      -0.0122,  0,       0,       0,       0]
    - [ 0,       0,       0,       1,       0,       0,       0,       0,       0]
    - [ 0,       0,       0,       0,       1,       0,       0,       0,       0]
    - [ 0,       0,       0,       0,       0,       1,       0,       0,       0]
  B:                         # paper: eq. (5), B_b
    - [  0,        0,       0,       0     ]
    - [  0,        0,       0,       0     ]
    - [-20.9312,   0,       0.0547, -0.0015]
    - [  0,        8.3494,  0,       0.0260]
    - [  0,       -0.0025, 10.0876, -0.0281]
    - [  0,        0.0016,  0.1337,  3.3981]
    - [  0,        0,       0,       0     ]
    - [  0,        0,       0,       0     ]
    - [  0,        0,       0,       0     ]

# The paper tunes a structured H-infinity static gain but does not publish it (Sec. 3.2).
# assumption: LQR with Bryson's rule, Q_ii = 1/x_max^2, R_jj = 1/u_max^2, from these acceptable
# excursions about hover:
#   u, v, w  <= 0.5 m/s    (slow station keeping near a wall)        -> 4
#   p, q, r  <= 0.5 rad/s  (about 30 deg/s)                           -> 4
#   phi, theta <= 0.1 rad  (about 6 deg: the arm works close to a wall) -> 100
#   psi      <= 0.2 rad    (about 11 deg)                             -> 25
#   each normalised input <= 0.25 of its [-1, 1] range (leaves room for trim and the
#   adaptive input u_ad)                                              -> 16
# Equal input weights (R = 16 I) keep LQR's return-difference guarantee sigma_min(I + L) >= 1
# at the plant input in the unweighted norm.
inner_loop:
  method: lqr
  Q:                         # assumption: Bryson's rule, see above
    - [4, 0, 0, 0, 0, 0,   0,   0,  0]
    - [0, 4, 0, 0, 0, 0,   0,   0,  0]
    - [0, 0, 4, 0, 0, 0,   0,   0,  0]
    - [0, 0, 0, 4, 0, 0,   0,   0,  0]
    - [0, 0, 0, 0, 4, 0,   0,   0,  0]
    - [0, 0, 0, 0, 0, 4,   0,   0,  0]
    - [0, 0, 0, 0, 0, 0, 100,   0,  0]
    - [0, 0, 0, 0, 0, 0,   0, 100,  0]
    - [0, 0, 0, 0, 0, 0,   0,   0, 25]
  R:                         # assumption: Bryson's rule, see above
    - [16,  0,  0,  0]
    - [ 0, 16,  0,  0]
    - [ 0,  0, 16,  0]
    - [ 0,  0,  0, 16]

arm:
  base_rotation_z_deg: 90    # paper: Sec. 2.1, Sigma_0 = Sigma_b rotated 90 deg about Z_b
  base_offset: [0, 0, 0]     # paper: Sec. 2.1, Sigma_0 coincides with the origin of Sigma_b
  # Link masses, centres of mass and inertias are not published; only m_total - m_b = 0.9 kg.
  # assumption: 0.35 + 0.30 + 0.25 kg. Link 1 carries the joint-2 servo and its bracket (and
  # the joint-1 servo horn); link 2 a 0.15 m tube plus the joint-3 servo at the elbow; link 3 a
  # 0.16 m tube plus the end effector at its tip. Dynamixel XH430: 82 g, 28.5 x 46.5 x 34 mm.
  # Inertias: slender-rod m L^2 / 12 across the link plus the servo's box inertia, rounded up.
  # All three joints: Dynamixel XH430-W350 (stall 4.1 N m at 12 V, no-load 46 rpm = 4.8 rad/s);
  # chosen over the -W210 (3.0 N m) because the shoulder holds ~0.8 N m of gravity torque at full
  # extension plus ~1.6 N m from a 5 N contact force on the 0.31 m reach.
  # armature = 0.003 kg m^2: assumption, the servo rotor's inertia reflected through the 353.5:1
  # gearbox; it dominates the hanging arm's inertia about joint 1 (~1e-4 kg m^2).
  # qdd_max = 10 rad/s^2: assumption, the servos' profile-acceleration limit; the severe
  # trajectories of eq. (42) need at most pi/3 (pi/4)^2 = 0.65 rad/s^2.
  links:
    - a: 0.0                 # paper: Table 2
      alpha_deg: 90          # paper: Table 2
      d: 0.08                # paper: Table 2
      theta_offset_deg: 0    # paper: Table 2 (q = theta; q0 = [0, 90, 0] deg, Sec. 3.4.1)
      q_min_deg: -90         # paper: Table 2
      q_max_deg: 90          # paper: Table 2
      mass: 0.35             # assumption: servo 2 + bracket, see above
      com: [0, -0.03, 0]     # assumption: 3 cm above Sigma_1 along the link (y_1 = z_0), near servo 2
      inertia:               # assumption: rod along y_1 plus servo box
        - [2.5e-4, 0,      0     ]
        - [0,      1.0e-4, 0     ]
        - [0,      0,      2.5e-4]
      tau_max: 4.1           # assumption: XH430-W350 stall torque at 12 V
      qd_max: 4.8            # assumption: XH430-W350 no-load speed at 12 V
      qdd_max: 10            # assumption: profile-acceleration limit, see above
      armature: 0.003        # assumption: XH430 rotor ~2.4e-8 kg m^2 x gear ratio 353.5^2, see above
    - a: 0.15                # paper: Table 2
      alpha_deg: 0           # paper: Table 2
      d: 0.0                 # paper: Table 2
      theta_offset_deg: 0    # paper: Table 2
      q_min_deg: 0           # paper: Table 2
      q_max_deg: 150         # paper: Table 2
      mass: 0.30             # assumption: tube + servo 3, see above
      com: [-0.06, 0, 0]     # assumption: tube centre at -0.075 m pulled toward servo 3 at the elbow
      inertia:               # assumption: rod along x_2 (0.3 * 0.15^2 / 12 = 5.6e-4) rounded up
        - [1.0e-4, 0,      0     ]
        - [0,      7.0e-4, 0     ]
        - [0,      0,      7.0e-4]
      tau_max: 4.1           # assumption: XH430-W350 stall torque at 12 V
      qd_max: 4.8            # assumption: XH430-W350 no-load speed at 12 V
      qdd_max: 10            # assumption: profile-acceleration limit, see above
      armature: 0.003        # assumption: XH430 rotor ~2.4e-8 kg m^2 x gear ratio 353.5^2, see above
    - a: 0.16                # paper: Table 2
      alpha_deg: 0           # paper: Table 2
      d: 0.0                 # paper: Table 2
      theta_offset_deg: 0    # paper: Table 2
      q_min_deg: -150        # paper: Table 2
      q_max_deg: 0           # paper: Table 2
      mass: 0.25             # assumption: tube + end effector, see above
      com: [-0.05, 0, 0]     # assumption: end effector (~0.15 kg) near the tip Sigma_3
      inertia:               # assumption: rod along x_3 (0.25 * 0.16^2 / 12 = 5.3e-4) rounded up
        - [0.8e-4, 0,      0     ]
        - [0,      6.0e-4, 0     ]
        - [0,      0,      6.0e-4]
      tau_max: 4.1           # assumption: XH430-W350 stall torque at 12 V
      qd_max: 4.8            # assumption: XH430-W350 no-load speed at 12 V
      qdd_max: 10            # assumption: profile-acceleration limit, see above
      armature: 0.003        # assumption: XH430 rotor ~2.4e-8 kg m^2 x gear ratio 353.5^2, see above

adaptive:
  gamma: 1000                # paper: eq. (36)
  epsilon_mu: 0.1            # assumption: projection tolerance; 0.1 is the usual choice in the L1 literature (Hovakimyan & Cao)
  bound_relaxation: 1.2      # paper: Sec. 3.2, M = 1.2 x arm disturbance at the extreme pose and max joint acceleration
  # assumption: the state predictor (16) with error feedback - k_sp (eta_hat - eta), k_sp in 1/s (the paper
  # has none: design/specs/paper_as_published.yaml). Without it the estimation loop (16)+(18) is nearly
  # undamped (13.1 Hz, zeta ~ 1e-4) and grows in contact (README, issue 13); 7 1/s is where its sampled
  # error dynamics decay fastest (spectral radius 0.99164 at 400 Hz, against 0.99989 without feedback).
  predictor_gain: 7          # assumption: see above (1/s)
  # assumption: C(s) = w^3 / ((s + w)(s^2 + 2 zeta w s + w^2)) I with w = 10 rad/s, zeta = 0.7, in place
  # of the paper's 25 / (s^2 + 6 s + 25) I (eq. (36)): H_b^-1(s) differentiates the outputs u and v
  # three times (relative degree 3 through the attitude), so (23b) needs relative degree >= 3; see
  # design/specs/paper_as_published.yaml for the paper's filter and its verdict. w = 10 rad/s keeps
  # the same damping and twice the paper's bandwidth, which the hover-swing comparison needs (README).
  filter:
    num: [1000]              # assumption: w^3, see above
    den: [1, 24, 240, 1000]  # assumption: (s + 10)(s^2 + 14 s + 100), see above

impedance:
  # `amcgen design` tunes K_P, K_D from the paper's gains (Ipopt, impedance_tune.h) and reports both.
  K_P: 100                   # paper: Sec. 3.3, K_P = 100 I (N/m), the tuning's start
  K_D: 85                    # paper: Sec. 3.3, K_D = 85 I (N s/m), the tuning's start
  tune:
    F_max: 5                 # paper: Sec. 3.4.2, the impedance controller's first impact "less than 5 N"
    zeta_min: 0.7            # assumption: contact-mode damping ratio of eq. (40) at least 0.7
    approach_speed: 0.1      # assumption: end-effector speed at first contact, m/s
  contact_b: [0, 0.155, 0.2]  # assumption: the sideways reach of the contact scenario (Sec. 3.4.2), body frame (m)

environment:
  k_wall: 10000              # paper: Sec. 3.4.2, k_wall = 10,000 (N/m)
  wall_damping: 0            # assumption: eq. (14) is a pure spring

vehicle:
  m_total: 5.5               # paper: Table 1
  m_b: 4.6                   # paper: Table 1
  I_b:                       # paper: Table 1 (diagonal; products of inertia not given, assumption: 0)
    - [0.092, 0,     0    ]
    - [0,     0.283, 0    ]
    - [0,     0,     0.245]
  p_cd: 0.32                 # paper: Table 1
  duct_radius: 0.165         # paper: Table 1
  blades_per_disc: 4         # paper: Table 1
  blade_chord: 0.027         # paper: Table 1
  blade_root_attack_deg: 35  # paper: Table 1
  max_grasp_mass: 0.5        # paper: Sec. 2.1

requirements:
  disk_margin:               # paper: Fig. 5, multivariable disk margin of the inner loop
    gain_db: 6               # paper: Fig. 5
    phase_deg: 45            # paper: Fig. 5
  time_delay_margin_s: 0.02  # assumption: IMU filtering + PWM/ESC latency on Navio2 ~10 ms, twice that
  spectral_abscissa_max: -0.1  # assumption: slowest closed-loop mode decays with a time constant <= 10 s

implementation:
  rate_hz: 400               # assumption: typical Navio2 (ArduPilot) fast-loop rate
  input_delay_s: 0           # assumption: computation delay ignored at first (time_delay_margin_s covers it)
  plant_rate_hz: 1000        # assumption: minimum plant integration rate, well above the fastest closed-loop mode (~10 rad/s); the simulator rounds it up to a multiple of rate_hz
