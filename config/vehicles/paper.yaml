# The AUV of Sun et al. (Table 1), itself taken from Sebastian & Sotelo (2007).
# Conventions: SI units; world NED, body FRD; body origin at the centre of buoyancy.
vehicle: sun2019_table1
frame: {world: NED, body: FRD, origin: CB}

# Section II / eq. 8, semi-decoupled surge, sway, heave and yaw, exactly as Table 1:
#   m_u u' - c_u v r + d_u u|u| = tau_u + d_u(t)
#   m_v v' + c_v u r + d_v v|v| = d_v(t)            (sway unactuated)
#   m_w w'           + d_w w|w| = tau_w + d_w(t)
#   m_r r' + c_r u v + d_r r|r| = tau_r + d_r(t)
# Sway is not in Table 1: for a symmetric hull it takes the heave values (m_v = m_w,
# d_v = d_w) and c_v = m_u. Table 1 gives the yaw Coriolis coefficient as 133.5, although
# the rigid-body-plus-added-mass derivation gives m_v - m_u = 226 - 82.5 = 143.5; the
# table's value is kept here (the 6-DOF section below yields 143.5 by construction).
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

# A 6-DOF (eq. 1-2) vehicle consistent with Table 1, for model `fossen6dof`.
# Table 1 fixes only the sums m - X_udot = 82.5, m - Z_wdot = 226 and Iz - N_rdot = 10.84
# and the quadratic drags; the split into rigid body and added mass, roll/pitch
# inertia and damping and the metacentric height are assumptions of this file:
# m = 82.5 kg with the added mass in sway/heave, a symmetric hull (pitch = yaw values),
# and the centre of gravity 0.3 m below the centre of buoyancy. That metacentric height is
# what keeps this finless hull's pitch statically stable against its Munk moment
# (m_w - m_u) u w = 143.5 u w: z_g W = 243 N m/rad > 143.5 u^2 for u < 1.3 m/s.
rho: 1025.0
g: 9.81
rigid_body:
  mass: 82.5
  inertia: {Ixx: 8.43, Iyy: 18.27, Izz: 10.84}   # about the CB: 1.0 and 10.84 about the CG + m z_g^2
  r_g: [0.0, 0.0, 0.3]
  r_b: [0.0, 0.0, 0.0]
hydrostatics:
  W: 809.325     # N, mass * g
  B: 809.325     # N, neutral buoyancy
added_mass:
  X_udot: 0.0
  Y_vdot: -143.5
  Z_wdot: -143.5
  K_pdot: 0.0
  M_qdot: 0.0
  N_rdot: 0.0
damping_linear: {X_u: 0.0, Y_v: 0.0, Z_w: 0.0, K_p: -2.0, M_q: 0.0, N_r: 0.0}
damping_quadratic:
  X_uu: -100.0
  Y_vv: -215.25
  Z_ww: -215.25
  K_pp: -1.0
  M_qq: -9.0
  N_rr: -9.0

# Actuator limits |tau_i| <= limit, FRD (X, Y, Z [N], K, M, N [N m]); the plant clips every
# command to them (and counts it), so no command, however absurd, makes the integration
# overflow. Table 1 gives no actuator data: surge, heave and yaw are the controller's limits
# in config/paper.yaml (tau_max); sway, roll and pitch are given the surge/yaw values for
# 6-DOF studies (a fully actuated vehicle).
actuator_limits: {X: 300.0, Y: 300.0, Z: 500.0, K: 100.0, M: 100.0, N: 100.0}

# Thrusters for plant_sim's `actuation: thrusters` (core/thrusters.py; the paper does not give
# any, so this layout is an assumption of this file): two stern thrusters along the hull axis,
# 0.35 m to either side of it, for surge and yaw, and two vertical thrusters 0.5 m fore and aft
# of the CB for heave and pitch. Sway and roll are not actuated. Limits: +-150 N each stern
# thruster (X up to 300 N, N up to 105 N m), +-250 N each vertical one (Z up to 500 N, M up to
# 250 N m); a first-order lag of 0.1 s and at most 2,000 N/s, typical of small electric thrusters;
# no thrust for a command under 0.5 N (dead-band); thrust = k_n n|n| with k_n chosen so that the
# limit is reached at 3,000 rpm (314 rad/s): 150 / 314.16^2 = 1.52e-3 and 250 / 314.16^2 = 2.53e-3
# N/(rad/s)^2, so thruster_cmd also carries propeller speeds.
# FRD: x forward, y starboard, z down; positions from the CB [m], directions unit vectors.
thrusters:
  - {name: stern_port,      position: [-0.8, -0.35, 0.0], direction: [1.0, 0.0, 0.0], f_min: -150.0, f_max: 150.0, rate_max: 2000.0, time_constant: 0.1, dead_band: 0.5, k_n: 1.52e-3}
  - {name: stern_starboard, position: [-0.8,  0.35, 0.0], direction: [1.0, 0.0, 0.0], f_min: -150.0, f_max: 150.0, rate_max: 2000.0, time_constant: 0.1, dead_band: 0.5, k_n: 1.52e-3}
  - {name: vertical_fore,   position: [ 0.5,  0.0,  0.0], direction: [0.0, 0.0, 1.0], f_min: -250.0, f_max: 250.0, rate_max: 2000.0, time_constant: 0.1, dead_band: 0.5, k_n: 2.53e-3}
  - {name: vertical_aft,    position: [-0.5,  0.0,  0.0], direction: [0.0, 0.0, 1.0], f_min: -250.0, f_max: 250.0, rate_max: 2000.0, time_constant: 0.1, dead_band: 0.5, k_n: 2.53e-3}
