# A test vehicle: the paper's Table 1 coefficients only (no 6-DOF section, no thrusters, no fins).
semi_decoupled:
  m_u: 82.5      # kg
  m_v: 226.0     # kg      (assumed = m_w)
  m_w: 226.0     # kg
  m_r: 10.84     # kg m^2
  c_u: 226.0     # kg      surge:  -c_u v r
  c_v: 82.5      # kg      sway:   +c_v u r (assumed = m_u)
  c_r: 133.5     # kg      yaw:    +c_r u v (Table 1)
  d_u: 100.0     # N/(m/s)^2
  d_v: 215.25    # N/(m/s)^2 (assumed = d_w)
  d_w: 215.25    # N/(m/s)^2
  d_r: 9.0       # N m/(rad/s)^2
