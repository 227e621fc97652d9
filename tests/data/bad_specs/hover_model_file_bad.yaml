# expect: hover_model at line 3
# hover_model names a file whose A is 2 x 3 for 2 states (included/A_wrong_dimensions.yaml:5)
hover_model: included/A_wrong_dimensions.yaml
inner_loop:
  method: import
  K: [[1, 2]]
arm:
  base_rotation_z_deg: 90
  links:
    - a: 0.1
      alpha_deg: 0
      d: 0
      theta_offset_deg: 0
      q_min_deg: -90
      q_max_deg: 90
      mass: 0.5
      com: [-0.05, 0, 0]
      inertia: [[1e-4, 0, 0], [0, 4e-4, 0], [0, 0, 4e-4]]
      tau_max: 1
      qd_max: 5
      qdd_max: 10
adaptive:
  gamma: 100
  epsilon_mu: 0.1
  filter: {num: [4], den: [1, 4]}
impedance: {K_P: 100, K_D: 20}
environment: {k_wall: 1000}
vehicle: {m_total: 1.5, m_b: 1.0, I_b: [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.02]]}
requirements:
  disk_margin: {gain_db: 6, phase_deg: 45}
implementation: {rate_hz: 100, plant_rate_hz: 1000}
