# Parameters of tire_force_node, each at its default, with its meaning, unit and range.
# Generated from the parameter specs by
#   python -m tire_force_node.node.write_reference config/tire_force_node.yaml --markdown docs/node_parameters.md
# Start the node with it:
#   tire_force_node --ros-args --params-file config/tire_force_node.yaml
# Floating-point values need a decimal point (1.0, not 1): ROS parameters are typed.
# A wheel W or an axle (front_axle, rear_axle: four wheels) may override any model parameter
#   for itself: W.MODEL.PARAM, e.g. rear_left.mf61.tir_file (wheel beats axle beats shared).
/**:
  ros__parameters:
    # Use /clock (simulation or bag time) instead of the system clock: diagnostics stamps and
    #   period, arrival times of unstamped messages
    use_sim_time: false
    # Wheel names W (read-only). Each wheel has the inputs W/slip, W/load, W/velocity, the output
    #   W/force and the parameter W.frame_id
    wheels: [front_left, front_right, rear_left, rear_right]
    # Tire model published on W/force, changeable at runtime; allowed: one of magic_formula,
    #   dugoff, modified_dugoff, mf61, mf52, linear
    model: magic_formula
    # Also publish W/force/<model> for every model, for side-by-side comparison
    publish_all_models: false
    # Wheel-plane speed u in m/s used for a slip message when its wheel has no W/velocity within
    #   velocity_timeout of it (none yet, or only older ones); allowed: [0, 150]
    speed: 15.0
    # Longest time in s a slip message's load may be older than the slip: the load of its own
    #   header stamp, else the latest one before it (by arrival time when a stamp is zero); without
    #   one the slip is stale; allowed: [0, 86400]
    load_timeout: 0.1
    # Longest time in s a slip message's W/velocity may be older than the slip: the one of its own
    #   header stamp, else the latest one before it (by arrival time when a stamp is zero); without
    #   one the parameter speed is used and the slip counts as stale_velocity; allowed: [0, 86400]
    velocity_timeout: 0.5
    # Most slip messages answered by one model call. Slips of different wheels wait until the batch
    #   holds batch_size (or one per wheel), a wheel sends its next slip, a parameter changes, or 1
    #   ms has passed since the first. 1 answers each slip at once; the number of wheels answers a
    #   whole estimator cycle with one call (least CPU, longest wait for the first wheel); allowed:
    #   [1, 1000]
    batch_size: 2
    # QoS reliability of the input subscriptions (read-only). best_effort with input_depth 5 is the
    #   sensor-data profile and matches reliable and best-effort publishers; allowed: one of
    #   best_effort, reliable
    input_reliability: best_effort
    # QoS history depth (keep last) of each input subscription, messages (read-only); allowed: [1,
    #   1000]
    input_depth: 5
    # QoS reliability of the W/force publishers (read-only); allowed: one of reliable, best_effort
    output_reliability: reliable
    # QoS history depth (keep last) of each output publisher, messages (read-only); allowed: [1,
    #   1000]
    output_depth: 10
    front_left:
      # frame_id of the front_left/force outputs; allowed: a TF frame name of at most 256
      #   characters: letters, digits, _ and / between names, no leading /
      frame_id: front_left
    front_right:
      # frame_id of the front_right/force outputs; allowed: a TF frame name of at most 256
      #   characters: letters, digits, _ and / between names, no leading /
      frame_id: front_right
    rear_left:
      # frame_id of the rear_left/force outputs; allowed: a TF frame name of at most 256
      #   characters: letters, digits, _ and / between names, no leading /
      frame_id: rear_left
    rear_right:
      # frame_id of the rear_right/force outputs; allowed: a TF frame name of at most 256
      #   characters: letters, digits, _ and / between names, no leading /
      frame_id: rear_right
    magic_formula:
      # magic_formula: Coefficient source: bakker1987 (load-dependent table) or fixed (the b*, c*,
      #   d*, e*, sh*, sv* parameters); allowed: one of bakker1987, fixed
      coefficients: bakker1987
      # magic_formula: Road friction scale: multiplies every peak D, keeps the slip stiffness;
      #   unit: dimensionless; allowed: (0, 3]
      friction_scale: 1.0
      # magic_formula: fixed set: stiffness factor B of Fx(kappa), per unit slip ratio; unit: per
      #   unit slip ratio; allowed: (0, 1e+09]
      bx: 18.433687525905302
      # magic_formula: fixed set: shape factor C of Fx(kappa); unit: dimensionless; allowed: (0, 4]
      cx: 1.65
      # magic_formula: fixed set: peak factor D of Fx(kappa), N; unit: N; allowed: [0, 1e+09]
      dx: 4235.2
      # magic_formula: fixed set: curvature factor E of Fx(kappa) (E <= 1); unit: dimensionless;
      #   allowed: [-1e+09, 1]
      ex: 0.614
      # magic_formula: fixed set: horizontal shift Sh of Fx(kappa), 1; unit: 1; allowed: [-1e+09,
      #   1e+09]
      shx: 0.0
      # magic_formula: fixed set: vertical shift Sv of Fx(kappa), N; unit: N; allowed: [-1e+09,
      #   1e+09]
      svx: 0.0
      # magic_formula: fixed set: stiffness factor B of -Fy(alpha), 1/rad; unit: 1/rad; allowed:
      #   (0, 1e+09]
      by: 12.269243877189767
      # magic_formula: fixed set: shape factor C of -Fy(alpha); unit: dimensionless; allowed: (0,
      #   4]
      cy: 1.3
      # magic_formula: fixed set: peak factor D of -Fy(alpha), N; unit: N; allowed: [0, 1e+09]
      dy: 3690.4
      # magic_formula: fixed set: curvature factor E of -Fy(alpha) (E <= 1); unit: dimensionless;
      #   allowed: [-1e+09, 1]
      ey: -0.709
      # magic_formula: fixed set: horizontal shift Sh of -Fy(alpha), rad; unit: rad; allowed:
      #   [-1e+09, 1e+09]
      shy: 0.0
      # magic_formula: fixed set: vertical shift Sv of -Fy(alpha), N; unit: N; allowed: [-1e+09,
      #   1e+09]
      svy: 0.0
      # magic_formula: fixed set: stiffness factor B of Mz(alpha), 1/rad; unit: 1/rad; allowed: (0,
      #   1e+09]
      bz: 11.881927067517562
      # magic_formula: fixed set: shape factor C of Mz(alpha); unit: dimensionless; allowed: (0, 4]
      cz: 2.4
      # magic_formula: fixed set: peak factor D of Mz(alpha), N*m; unit: N*m; allowed: [0, 1e+09]
      dz: 52.64
      # magic_formula: fixed set: curvature factor E of Mz(alpha) (E <= 1); unit: dimensionless;
      #   allowed: [-1e+09, 1]
      ez: -2.588
      # magic_formula: fixed set: horizontal shift Sh of Mz(alpha), rad; unit: rad; allowed:
      #   [-1e+09, 1e+09]
      shz: 0.0
      # magic_formula: fixed set: vertical shift Sv of Mz(alpha), N*m; unit: N*m; allowed: [-1e+09,
      #   1e+09]
      svz: 0.0
    dugoff:
      # dugoff: Longitudinal slip stiffness Ca (force per unit slip ratio), N; unit: N; allowed:
      #   (0, 1e+09]
      longitudinal_stiffness: 80000.0
      # dugoff: Cornering stiffness Cb, N/rad; unit: N/rad; allowed: (0, 1e+09]
      cornering_stiffness: 26000.0
      # dugoff: Peak road friction coefficient at zero sliding speed; unit: dimensionless; allowed:
      #   (0, 3]
      mu0: 0.83
      # dugoff: Friction reduction factor As: mu = mu0 * (1 - As * Vs), s/m; unit: s/m; allowed:
      #   [0, 1]
      friction_reduction: 0.0115
    modified_dugoff:
      # modified_dugoff: Longitudinal slip stiffness Ca (force per unit slip ratio), N; unit: N;
      #   allowed: (0, 1e+09]
      longitudinal_stiffness: 80000.0
      # modified_dugoff: Cornering stiffness Cb, N/rad; unit: N/rad; allowed: (0, 1e+09]
      cornering_stiffness: 26000.0
      # modified_dugoff: Peak road friction coefficient at zero sliding speed; unit: dimensionless;
      #   allowed: (0, 3]
      mu0: 0.83
      # modified_dugoff: Friction reduction factor As: mu = mu0 * (1 - As * Vs), s/m; unit: s/m;
      #   allowed: [0, 1]
      friction_reduction: 0.0115
      # modified_dugoff: g_x: constant part of the kappa^2 coefficient; unit: dimensionless;
      #   allowed: [-1e+09, 1e+09]
      gx_quadratic: 1.15
      # modified_dugoff: g_x: mu part of the kappa^2 coefficient; unit: dimensionless; allowed:
      #   [-1e+09, 1e+09]
      gx_quadratic_mu: 0.75
      # modified_dugoff: g_x: constant part of the |kappa| coefficient; unit: dimensionless;
      #   allowed: [-1e+09, 1e+09]
      gx_linear: 1.63
      # modified_dugoff: g_x: mu part of the |kappa| coefficient; unit: dimensionless; allowed:
      #   [-1e+09, 1e+09]
      gx_linear_mu: 0.75
      # modified_dugoff: g_x: value at zero slip (stiffness factor); unit: dimensionless; allowed:
      #   [0, 1e+09]
      gx_constant: 1.5
      # modified_dugoff: g_y: |tan(alpha)| coefficient is (mu - gy_linear); unit: dimensionless;
      #   allowed: [-1e+09, 1e+09]
      gy_linear: 1.6
      # modified_dugoff: g_y: value at zero slip angle (stiffness factor); unit: dimensionless;
      #   allowed: [0, 1e+09]
      gy_constant: 1.5
    mf61:
      # mf61: Tyre property file (.tir, FITTYP 61 or 62): the name of a shipped file
      #   (car_205_60R15.tir, van_185_80R14.tir, van_185_80R14_mf52.tir) or a path; allowed: a
      #   string
      tir_file: car_205_60R15.tir
      # mf61: Inflation pressure, Pa; 0 uses the INFLPRES of the file. Must lie in its [PRESMIN,
      #   PRESMAX]; unit: Pa; allowed: [0, 1e+08]
      pressure: 0.0
      # mf61: Road friction scale: multiplies LMUX and LMUY of the file (peak friction), keeps the
      #   slip stiffness; unit: dimensionless; allowed: (0, 3]
      friction_scale: 1.0
      # mf61: Side the tyre is mounted on: file (as measured, TYRESIDE), left or right; a side
      #   other than TYRESIDE mirrors the tyre; allowed: one of file, left, right
      tyre_side: file
      # mf61: Scaling factor LFZO (nominal (rated) load) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LFZO: -1.0
      # mf61: Scaling factor LCX (Fx shape factor) of [SCALING_COEFFICIENTS]; -1 takes the file's
      #   value; unit: dimensionless; allowed: [0, 100] or -1
      LCX: -1.0
      # mf61: Scaling factor LMUX (Fx peak friction coefficient) of [SCALING_COEFFICIENTS]; -1
      #   takes the file's value; unit: dimensionless; allowed: [0, 100] or -1
      LMUX: -1.0
      # mf61: Scaling factor LEX (Fx curvature factor) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LEX: -1.0
      # mf61: Scaling factor LKX (Fx slip stiffness) of [SCALING_COEFFICIENTS]; -1 takes the file's
      #   value; unit: dimensionless; allowed: [0, 100] or -1
      LKX: -1.0
      # mf61: Scaling factor LHX (Fx horizontal shift) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LHX: -1.0
      # mf61: Scaling factor LVX (Fx vertical shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
      #   value; unit: dimensionless; allowed: [0, 100] or -1
      LVX: -1.0
      # mf61: Scaling factor LCY (Fy shape factor) of [SCALING_COEFFICIENTS]; -1 takes the file's
      #   value; unit: dimensionless; allowed: [0, 100] or -1
      LCY: -1.0
      # mf61: Scaling factor LMUY (Fy peak friction coefficient) of [SCALING_COEFFICIENTS]; -1
      #   takes the file's value; unit: dimensionless; allowed: [0, 100] or -1
      LMUY: -1.0
      # mf61: Scaling factor LEY (Fy curvature factor) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LEY: -1.0
      # mf61: Scaling factor LKY (Fy cornering stiffness) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LKY: -1.0
      # mf61: Scaling factor LKYC (Fy camber stiffness) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LKYC: -1.0
      # mf61: Scaling factor LKZC (Mz camber stiffness) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LKZC: -1.0
      # mf61: Scaling factor LHY (Fy horizontal shift) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LHY: -1.0
      # mf61: Scaling factor LVY (Fy vertical shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
      #   value; unit: dimensionless; allowed: [0, 100] or -1
      LVY: -1.0
      # mf61: Scaling factor LTR (peak of pneumatic trail) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LTR: -1.0
      # mf61: Scaling factor LRES (offset of residual torque) of [SCALING_COEFFICIENTS]; -1 takes
      #   the file's value; unit: dimensionless; allowed: [0, 100] or -1
      LRES: -1.0
      # mf61: Scaling factor LXAL (alpha influence on Fx) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LXAL: -1.0
      # mf61: Scaling factor LYKA (kappa influence on Fy) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LYKA: -1.0
      # mf61: Scaling factor LVYKA (kappa-induced Fy) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LVYKA: -1.0
      # mf61: Scaling factor LS (moment arm of Fx) of [SCALING_COEFFICIENTS]; -1 takes the file's
      #   value; unit: dimensionless; allowed: [0, 100] or -1
      LS: -1.0
      # mf61: Scaling factor LMX (overturning moment) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LMX: -1.0
      # mf61: Scaling factor LVMX (Mx vertical shift) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LVMX: -1.0
      # mf61: Scaling factor LMY (rolling resistance moment) of [SCALING_COEFFICIENTS]; -1 takes
      #   the file's value; unit: dimensionless; allowed: [0, 100] or -1
      LMY: -1.0
      # mf61: Scaling factor LMUV (speed decay of friction) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LMUV: -1.0
    mf52:
      # mf52: Tyre property file (.tir, FITTYP 6 or 21, or PROPERTY_FILE_FORMAT PAC2002): the name
      #   of a shipped file (car_205_60R15.tir, van_185_80R14.tir, van_185_80R14_mf52.tir) or a
      #   path; allowed: a string
      tir_file: van_185_80R14_mf52.tir
      # mf52: Road friction scale: multiplies LMUX and LMUY of the file (peak friction), keeps the
      #   slip stiffness; unit: dimensionless; allowed: (0, 3]
      friction_scale: 1.0
      # mf52: Side the tyre is mounted on: file (as measured, TYRESIDE), left or right; a side
      #   other than TYRESIDE mirrors the tyre; allowed: one of file, left, right
      tyre_side: file
      # mf52: Scaling factor LFZO (nominal (rated) load) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LFZO: -1.0
      # mf52: Scaling factor LCX (Fx shape factor) of [SCALING_COEFFICIENTS]; -1 takes the file's
      #   value; unit: dimensionless; allowed: [0, 100] or -1
      LCX: -1.0
      # mf52: Scaling factor LMUX (Fx peak friction coefficient) of [SCALING_COEFFICIENTS]; -1
      #   takes the file's value; unit: dimensionless; allowed: [0, 100] or -1
      LMUX: -1.0
      # mf52: Scaling factor LEX (Fx curvature factor) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LEX: -1.0
      # mf52: Scaling factor LKX (Fx slip stiffness) of [SCALING_COEFFICIENTS]; -1 takes the file's
      #   value; unit: dimensionless; allowed: [0, 100] or -1
      LKX: -1.0
      # mf52: Scaling factor LHX (Fx horizontal shift) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LHX: -1.0
      # mf52: Scaling factor LVX (Fx vertical shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
      #   value; unit: dimensionless; allowed: [0, 100] or -1
      LVX: -1.0
      # mf52: Scaling factor LCY (Fy shape factor) of [SCALING_COEFFICIENTS]; -1 takes the file's
      #   value; unit: dimensionless; allowed: [0, 100] or -1
      LCY: -1.0
      # mf52: Scaling factor LMUY (Fy peak friction coefficient) of [SCALING_COEFFICIENTS]; -1
      #   takes the file's value; unit: dimensionless; allowed: [0, 100] or -1
      LMUY: -1.0
      # mf52: Scaling factor LEY (Fy curvature factor) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LEY: -1.0
      # mf52: Scaling factor LKY (Fy cornering stiffness) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LKY: -1.0
      # mf52: Scaling factor LKYC (Fy camber stiffness) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LKYC: -1.0
      # mf52: Scaling factor LKZC (Mz camber stiffness) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LKZC: -1.0
      # mf52: Scaling factor LHY (Fy horizontal shift) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LHY: -1.0
      # mf52: Scaling factor LVY (Fy vertical shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
      #   value; unit: dimensionless; allowed: [0, 100] or -1
      LVY: -1.0
      # mf52: Scaling factor LTR (peak of pneumatic trail) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LTR: -1.0
      # mf52: Scaling factor LRES (offset of residual torque) of [SCALING_COEFFICIENTS]; -1 takes
      #   the file's value; unit: dimensionless; allowed: [0, 100] or -1
      LRES: -1.0
      # mf52: Scaling factor LXAL (alpha influence on Fx) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LXAL: -1.0
      # mf52: Scaling factor LYKA (kappa influence on Fy) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LYKA: -1.0
      # mf52: Scaling factor LVYKA (kappa-induced Fy) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LVYKA: -1.0
      # mf52: Scaling factor LS (moment arm of Fx) of [SCALING_COEFFICIENTS]; -1 takes the file's
      #   value; unit: dimensionless; allowed: [0, 100] or -1
      LS: -1.0
      # mf52: Scaling factor LMX (overturning moment) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LMX: -1.0
      # mf52: Scaling factor LVMX (Mx vertical shift) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LVMX: -1.0
      # mf52: Scaling factor LMY (rolling resistance moment) of [SCALING_COEFFICIENTS]; -1 takes
      #   the file's value; unit: dimensionless; allowed: [0, 100] or -1
      LMY: -1.0
      # mf52: Scaling factor LMUV (speed decay of friction) of [SCALING_COEFFICIENTS]; -1 takes the
      #   file's value; unit: dimensionless; allowed: [0, 100] or -1
      LMUV: -1.0
    linear:
      # linear: Cornering stiffness C_alpha: -dFy/dalpha, N/rad; unit: N/rad; allowed: (0, 1e+09]
      cornering_stiffness: 26000.0
      # linear: Lateral force F0 at zero slip angle (wheel frame y), N; unit: N; allowed: [-1e+09,
      #   1e+09]
      lateral_offset: 0.0
      # linear: Slip stiffness C_kappa: dFx/dkappa, N; unit: N; allowed: (0, 1e+09]
      longitudinal_stiffness: 80000.0
