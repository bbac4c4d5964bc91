# LAUV (Light Autonomous Underwater Vehicle, LSTS / FEUP) vehicle file, read by
# lauv_dynamics.core.params.load_vehicle and by the simulator (`vehicle_file`).
# SI units; angles in degrees only where the key ends in _deg.
# Body frame FRD, origin at the centre of buoyancy (CB); Fossen/SNAME signs (tau = +coef * nu).
# Sources (see ../shared/lauv/PARAMETERS.md):
#   [D] LSTS/dune etc/common/vsim-models.ini [VSIM/Model/lauv] and src/Simulators/VSIM
#   [R] dreal/benchmarks auv/auv.drh (based on Estrela da Silva et al., MMAR 2007)
#   [U] uuvsimulator/lauv_gazebo URDF      [G] gym-auv 3-D LAUV model
#   [F] T. I. Fossen, Python Vehicle Simulator, vehicles/remus100.py (assumed for LAUV)
# Every key is required; unknown keys, wrong signs or non-finite values are rejected by name.
vehicle:
  name: lauv
  # --- rigid body ------------------------------------------------------------------
  m: 18.0              # kg          [R, U, G, D(2013)]
  W: 176.58            # N  = m g    [R, G]
  B: 177.58            # N  fully submerged; B - W = +1 N reserve buoyancy [R, G]
  rho: 1000.0          # kg/m^3, density the coefficients were derived with [D, R, G]
  g: 9.81              # m/s^2
  length: 1.08         # m           [U, G]
  diameter: 0.15       # m           [U, G]; also the hull section of the surface model
  x_g: 0.0             # m, CG rel. CB [R, U, G]
  y_g: 0.0             # m
  z_g: 0.01            # m, CG 1 cm below CB [R, U, G]
  Ixx: 0.035           # kg m^2 about CB [inferred: D/R totals 0.04 minus U added 0.005]
  Iyy: 0.8             # kg m^2 about CB [inferred: D/R totals 2.1 minus U added 1.3]
  Izz: 0.8             # kg m^2 about CB [inferred: D/R totals 2.1 minus U added 1.3]
  # --- added mass (M_A = -diag, design eq. 2.31) ---------------------------------------
  X_udot: -1.0         # kg          [D, U]
  Y_vdot: -16.0        # kg          [D, U]
  Z_wdot: -16.0        # kg          [D, U]
  K_pdot: -0.005       # kg m^2      [U]
  M_qdot: -1.3         # kg m^2      [U]
  N_rdot: -1.3         # kg m^2      [U]
  # --- linear damping --------------------------------------------------------------
  X_u: -2.4            # kg/s        [D, R, U, G]
  Y_v: -23.0           # kg/s        [D, R, U, G]
  Z_w: -23.0           # kg/s        [D, R, U, G]
  K_p: -0.3            # kg m^2/s    [D, R, U, G]
  M_q: -9.7            # kg m^2/s    [D, R, U, G]
  N_r: -9.7            # kg m^2/s    [D, R, U, G]
  Y_r: 11.5            # kg m/s, cross term [R, U, G] (D applies opposite signs)
  Z_q: -11.5           # kg m/s      [R, U, G]
  M_w: 3.1             # kg m/s      [R, U, G]
  N_v: -3.1            # kg m/s      [R, U, G]
  # --- quadratic damping (times |.|) -------------------------------------------------
  X_uu: -2.4           # kg/m        [D, R, U, G]
  Y_vv: -80.0          # kg/m        [D, R, U, G]
  Z_ww: -80.0          # kg/m        [D, R, U, G]
  K_pp: -0.0006        # kg m^2      [D, R, U, G]
  M_qq: -9.1           # kg m^2      [D, R, U, G]
  N_rr: -9.1           # kg m^2      [D, R, U, G]
  Y_rr: 0.3            # kg m, cross term [R, U, G]
  Z_qq: -0.3           # kg m        [R, U, G]
  M_ww: 1.5            # kg          [R, U, G]
  N_vv: -1.5           # kg          [R, U, G]
  # --- body + fin lift (times u) ------------------------------------------------------
  Y_uv: -20.6          # kg/m  [D, R]; = -(1/2) rho pi r^2 C_LB - (1/2) rho C_LF S_fin
  Y_ur: 3.84           # kg          [D, R]
  Z_uw: -20.6          # kg/m        [D, R]
  Z_uq: -3.84          # kg          [D, R]
  M_uw: -6.0           # kg          [D, R]
  M_uq: -1.53          # kg m        [D, R]
  N_uv: 6.0            # kg          [D, R]
  N_ur: -1.53          # kg m        [D, R]
  # --- fins (times u|u|, one gain per control plane; design eq. 2.51) ---------------------
  # Sign (project-wide): +rudder -> N < 0 -> turns to PORT; +elevator -> M < 0 -> NOSE DOWN.
  Y_uudr: 9.6          # N/(rad (m/s)^2)   [R] (D: 9.64 per fin)
  Z_uuds: -9.6         # N/(rad (m/s)^2)   [R]
  N_uudr: -3.84        # N m/(rad (m/s)^2) [R] = -9.6 * 0.4 m lever
  M_uuds: -3.84        # N m/(rad (m/s)^2) [R]
  # --- actuators ------------------------------------------------------------------------
  fin_max_deg: 25.0            # deg, deflection limit [D]
  fin_rate_max_deg_s: 300.0    # deg/s, rate limit [D allocator]
  fin_time_constant_s: 0.1     # s, first-order servo [F]
  rpm_max: 1700.0              # rpm [D]
  prop_time_constant_s: 1.0    # s, first-order rpm lag [F]
  x_prop: -0.555               # m, propeller on the centre line, aft of CB [D]
  # --- thruster, design eq. 2.49: T = T_nn |n| n + T_nVa |n| Va, n = rpm/60 rev/s, Va = (1-w) u
  # Fit (exact 2-parameter solve) to the steady points of [D], with the steady thrust equal to
  # the surge drag -X_u u - X_uu u|u| = 2.4 u + 2.4 u^2 (w = 0.056 fixed beforehand):
  #   900 rpm (15.000 rev/s) -> 1.0 m/s needs 4.800 N ; 1150 rpm (19.167 rev/s) -> 1.3 m/s needs 7.176 N
  #   solution T_nn = 0.124800, T_nVa = -1.644068 ; residuals with these rounded values -2.9e-6 N
  #   and -4.8e-6 N, i.e. steady speeds 1.0000 and 1.3000 m/s (tests/test_dynamics_thruster.py).
  #   Not used in the fit: D's "max speed 1.6 m/s" and "max 1700 rpm" are not one steady point for
  #   a quadratic law through the two points above (a 3-point least-squares fit gives T_nn < 0);
  #   this fit predicts 1.79 m/s at the 12 N thrust limit. Bollard thrust is capped by thrust_max_n.
  T_nn: 0.1248                 # N/(rev/s)^2
  T_nVa: -1.644068             # N/((rev/s)(m/s))
  wake_fraction: 0.056         # -, Va = 0.944 u as in [F]
  thrust_max_n: 12.0           # N [D HEAD] (25 N in D 2013)
