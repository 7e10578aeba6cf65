# Parameters of the pair tire_slip_estimator + tire_force_node (launch/vehicle_pair.launch.py),
# each with its meaning, unit and range; the estimator at the demo car's values.
# Generated from the parameter specs by
#   python -m tire_force_node.node.pair_config config/vehicle_pair.yaml --markdown docs/estimator_parameters.md
# Start the pair with it:
#   ros2 launch tire_force_node vehicle_pair.launch.py params_file:=config/vehicle_pair.yaml
# Offline, the same file:
#   tire_force_estimate IN OUT --params-file config/vehicle_pair.yaml
# Floating-point values need a decimal point (1.0, not 1): ROS parameters are typed.
# Names are flat (front_left.radius, not a front_left: group): `ros2 param load NODE FILE`
# merges the two sections, and a group of one would replace the other's.
/**:
  ros__parameters:
    # Use /clock (simulation or bag time) instead of the system clock: diagnostics stamps and
    #   period, arrival times of unstamped messages
    use_sim_time: false
tire_slip_estimator:
  ros__parameters:
    # Four wheel names W, in the roles front left, front right, rear left, rear right (read-only).
    #   Each wheel has the outputs W/slip, W/load, W/velocity and the parameters W.*; they must
    #   match the force node's wheels; allowed: a list of strings
    wheels: [front_left, front_right, rear_left, rear_right]
    # Vehicle mass (sprung and unsprung) carried by the four wheels; unit: kg; allowed: (0, 100000]
    vehicle.mass: 1600.0
    # Distance from the front to the rear axle; unit: m; allowed: (0, 30]
    vehicle.wheelbase: 2.7
    # Distance from the front axle back to the centre of gravity (at most the wheelbase); unit: m;
    #   allowed: [0, 30]
    vehicle.cg_to_front_axle: 1.2
    # Height of the centre of gravity above the ground; unit: m; allowed: [0, 10]
    vehicle.cg_height: 0.55
    # Front track: distance between the front wheels' contact centres; unit: m; allowed: (0, 10]
    vehicle.track_front: 1.6
    # Rear track; unit: m; allowed: (0, 10]
    vehicle.track_rear: 1.6
    # Share of the lateral load transfer taken by the front axle (its share of the roll stiffness);
    #   default the rear static share cg_to_front_axle / wheelbase; allowed: [0, 1]
    vehicle.front_roll_share: 0.4444444444444444
    # How far the centre of gravity is ahead of the odometry child frame's origin along x
    #   (negative: behind it); the odometry twist is the velocity of that origin; unit: m; allowed:
    #   [-30, 30]
    vehicle.reference_to_cg: 0.0
    # Rotation about z of the odometry twist's frame against the vehicle frame: the vehicle-frame
    #   velocity is the twist (after odom.lateral_velocity_offset) rotated by this angle; a twist
    #   that shows vy = -tan(angle) vx on a straight needs this angle; unit: rad; allowed: [-0.5,
    #   0.5]
    odom.yaw_offset: 0.0
    # Offset of the odometry's lateral velocity: subtracted from twist.linear.y; unit: m/s;
    #   allowed: [-5, 5]
    odom.lateral_velocity_offset: 0.0
    # Bias of the gyro's x axis: subtracted from angular_velocity.x (the estimator reads only z
    #   today; the bias is kept with the others for an IMU mounting rotation, which mixes x and y
    #   into the yaw rate); unit: rad/s; allowed: [-1, 1]
    imu.gyro_bias_x: 0.0
    # Bias of the gyro's y axis: subtracted from angular_velocity.y (see imu.gyro_bias_x); unit:
    #   rad/s; allowed: [-1, 1]
    imu.gyro_bias_y: 0.0
    # Bias of the gyro's z axis: subtracted from angular_velocity.z, the yaw rate; unit: rad/s;
    #   allowed: [-1, 1]
    imu.gyro_bias_z: 0.0
    # Wheel-centre speed below which slip ratio and slip angle are brought smoothly to 0 (and the
    #   slip-ratio denominator never falls below); unit: m/s; allowed: (0, 50]
    min_speed: 1.0
    # Longest distance between a joint_states stamp and the IMU samples used for it (by header
    #   stamps); farther ones are stale: no output; unit: s; allowed: (0, 86400]
    imu_timeout: 0.1
    # Longest distance between a joint_states stamp and the odometry samples used for it (by header
    #   stamps); farther ones are stale: no output; unit: s; allowed: (0, 86400]
    odom_timeout: 0.1
    # How odometry is aligned to a joint_states stamp: 'interpolate' between the samples around it
    #   (live, a message waits up to max_wait for the sample after it), or 'latest': the latest
    #   sample at or before it (live, no wait: for odometry slower than joint_states where latency
    #   counts); allowed: one of interpolate, latest
    odom_alignment: interpolate
    # Where the yaw rate comes from: the IMU's body rates turned about the vertical (levelled by
    #   the attitude), or the odometry's twist.angular.z; allowed: one of imu, odom
    yaw_rate_source: imu
    # IMU position along x (forward) from the odometry child frame's origin; the CG is at
    #   (vehicle.reference_to_cg, 0, 0) in that frame; unit: m; allowed: [-30, 30]
    imu.x: 0.8
    # IMU position along y (left) from the odometry child frame's origin; unit: m; allowed: [-10,
    #   10]
    imu.y: 0.3
    # IMU position along z (up) from the odometry child frame's origin, taken at the CG's height
    #   (positive: above the CG); unit: m; allowed: [-10, 10]
    imu.z: 0.35
    # Mounting roll of the IMU's frame relative to the vehicle frame (about x, after yaw and pitch:
    #   R = Rz(yaw) Ry(pitch) Rx(roll)); unit: rad; allowed: [-3.14159, 3.14159]
    imu.roll: 0.02
    # Mounting pitch of the IMU's frame (about y); unit: rad; allowed: [-1.5708, 1.5708]
    imu.pitch: -0.03
    # Mounting yaw of the IMU's frame (about z); unit: rad; allowed: [-3.14159, 3.14159]
    imu.yaw: 0.05
    # Where the body's roll and pitch come from: auto: the IMU's orientation where REP 145 says it
    #   is provided, else the odometry's pose; odom: the odometry's pose; filter: an attitude
    #   filter on the gyro and the accelerometer; none: level (the body frame as the road frame);
    #   allowed: one of auto, odom, filter, none
    attitude_source: auto
    # Time constant of the attitude filter's pull towards the accelerometer's gravity direction
    #   (attitude_source filter): longer trusts the gyro longer; unit: s; allowed: (0, 100]
    attitude_filter.time_constant: 1.0
    # Where the lateral velocity comes from: the odometry's twist.linear.y, or observer: estimated
    #   from lateral acceleration, yaw rate, speed, steering and the cornering stiffnesses (for an
    #   odometry without lateral velocity); allowed: one of odom, observer
    lateral_velocity_source: odom
    # Where the lateral specific force comes from: the IMU's, or odom: r v_x (loads) and r v_x +
    #   v_y' (observed forces) of the odometry at the CG, for a log without lateral acceleration (a
    #   road bank is then not in it); allowed: one of imu, odom
    lateral_acceleration_source: imu
    # Time constant of the observer's pull towards the tyre model's lateral velocity (its
    #   integration of the lateral acceleration carries it in between); unit: s; allowed: (0, 60]
    observer.time_constant: 0.3
    # Speed below which the observer takes the lateral velocity of rolling without slip (the rear
    #   axle's centre moving straight); unit: m/s; allowed: (0, 50]
    observer.min_speed: 3.0
    # Friction coefficient of the observer's axle model: each axle force saturates at friction
    #   times its load; allowed: [0.05, 3]
    observer.friction: 0.85
    # Cornering stiffness of the front axle (both wheels): lateral force per rad of slip angle at
    #   small angles; 0: unknown (the observer then refuses to run); unit: N/rad; allowed: [0,
    #   1e+07]
    vehicle.front_cornering_stiffness: 88700.0
    # Cornering stiffness of the rear axle (both wheels); 0: unknown; unit: N/rad; allowed: [0,
    #   1e+07]
    vehicle.rear_cornering_stiffness: 79150.0
    # Yaw moment of inertia about the centre of gravity; 0 = unknown: no axle lateral forces are
    #   observed; unit: kg m^2; allowed: [0, 1e+07]
    vehicle.yaw_inertia: 2700.0
    # Aerodynamic drag coefficient times frontal area (CdA); 0 = no drag in the longitudinal
    #   balance; unit: m^2; allowed: [0, 100]
    vehicle.drag_area: 0.65
    # Air density of the drag; unit: kg/m^3; allowed: (0, 10]
    vehicle.air_density: 1.2
    # Rolling-resistance coefficient f of each wheel's moment f R Fz in its spin balance (0: none;
    #   the tyre models' Fx already carry the rolling resistance at the contact); allowed: [0, 0.5]
    vehicle.rolling_resistance: 0.0094
    # Samples of the least-squares line that differentiates the yaw rate and wheel speeds and
    #   levels every input (odd): offline centred (no lag), live the last ones (lag (window - 1) /
    #   2 periods); unit: samples; allowed: [3, 1001]
    observed_force.window: 11
    # Standard deviation of each sample of the IMU's specific force x, y, for the forces'
    #   uncertainty; unit: m/s^2; allowed: [0, 100]
    observed_force.acceleration_noise: 0.05
    # Standard deviation of each yaw-rate sample; unit: rad/s; allowed: [0, 10]
    observed_force.yaw_rate_noise: 0.002
    # Standard deviation of each wheel joint velocity sample; unit: rad/s; allowed: [0, 100]
    observed_force.wheel_speed_noise: 0.02
    # Standard deviation of each effort (torque) sample; unit: N m; allowed: [0, 100000]
    observed_force.effort_noise: 1.0
    # Relative standard error of vehicle.mass; allowed: [0, 1]
    observed_force.mass_error: 0.02
    # Relative standard error of vehicle.yaw_inertia; allowed: [0, 1]
    observed_force.yaw_inertia_error: 0.05
    # Relative standard error of each W.inertia; allowed: [0, 1]
    observed_force.wheel_inertia_error: 0.1
    # JointState name of the front left wheel's rotation joint (velocity in rad/s); allowed: a
    #   string
    front_left.joint: front_left_wheel_joint
    # JointState name of the front left wheel's steering joint (position in rad, positive steering
    #   left, about +z); empty: not steered; allowed: a string
    front_left.steering_joint: front_left_steering_joint
    # Effective rolling radius of the front left wheel: omega * radius is its circumferential
    #   speed; unit: m; allowed: (0, 5]
    front_left.radius: 0.3
    # Sign of the front left wheel's joint velocity when it rolls forward; allowed: one of 1, -1
    front_left.joint_sign: 1
    # Static camber (inclination) of the front left wheel, ISO sign: positive tilts the wheel top
    #   to the right (-y); unit: rad; allowed: [-0.5, 0.5]
    front_left.camber: 0.0
    # Road-wheel angle of the front left wheel per unit of its steering joint's position (a
    #   negative value mirrors a steering sign opposite to the vehicle frame); allowed: [-10, 10]
    front_left.steering_scale: 1.0
    # Added to the front left wheel's scaled steering position to give its road-wheel angle (the
    #   angle the joint reads when the wheel points straight ahead, negated); unit: rad; allowed:
    #   [-0.5, 0.5]
    front_left.steering_offset: 0.0
    # Spin inertia of the front left wheel (with what turns with it); 0 = unknown: its Fx is not
    #   observed; unit: kg m^2; allowed: [0, 1000]
    front_left.inertia: 1.0
    # Whether the front left wheel joint's JointState effort is its drive/brake torque at the
    #   wheel, N m (then its Fx is observed from I w' = T - R Fx); needs W.inertia; allowed: true
    #   or false
    front_left.effort_is_torque: true
    # Sign of the front left wheel's effort when it drives the car forward; allowed: one of 1, -1
    front_left.effort_sign: 1
    # JointState name of the front right wheel's rotation joint (velocity in rad/s); allowed: a
    #   string
    front_right.joint: front_right_wheel_joint
    # JointState name of the front right wheel's steering joint (position in rad, positive steering
    #   left, about +z); empty: not steered; allowed: a string
    front_right.steering_joint: front_right_steering_joint
    # Effective rolling radius of the front right wheel: omega * radius is its circumferential
    #   speed; unit: m; allowed: (0, 5]
    front_right.radius: 0.3
    # Sign of the front right wheel's joint velocity when it rolls forward; allowed: one of 1, -1
    front_right.joint_sign: 1
    # Static camber (inclination) of the front right wheel, ISO sign: positive tilts the wheel top
    #   to the right (-y); unit: rad; allowed: [-0.5, 0.5]
    front_right.camber: 0.0
    # Road-wheel angle of the front right wheel per unit of its steering joint's position (a
    #   negative value mirrors a steering sign opposite to the vehicle frame); allowed: [-10, 10]
    front_right.steering_scale: 1.0
    # Added to the front right wheel's scaled steering position to give its road-wheel angle (the
    #   angle the joint reads when the wheel points straight ahead, negated); unit: rad; allowed:
    #   [-0.5, 0.5]
    front_right.steering_offset: 0.0
    # Spin inertia of the front right wheel (with what turns with it); 0 = unknown: its Fx is not
    #   observed; unit: kg m^2; allowed: [0, 1000]
    front_right.inertia: 1.0
    # Whether the front right wheel joint's JointState effort is its drive/brake torque at the
    #   wheel, N m (then its Fx is observed from I w' = T - R Fx); needs W.inertia; allowed: true
    #   or false
    front_right.effort_is_torque: true
    # Sign of the front right wheel's effort when it drives the car forward; allowed: one of 1, -1
    front_right.effort_sign: 1
    # JointState name of the rear left wheel's rotation joint (velocity in rad/s); allowed: a
    #   string
    rear_left.joint: rear_left_wheel_joint
    # JointState name of the rear left wheel's steering joint (position in rad, positive steering
    #   left, about +z); empty: not steered; allowed: a string
    rear_left.steering_joint: ''
    # Effective rolling radius of the rear left wheel: omega * radius is its circumferential speed;
    #   unit: m; allowed: (0, 5]
    rear_left.radius: 0.3
    # Sign of the rear left wheel's joint velocity when it rolls forward; allowed: one of 1, -1
    rear_left.joint_sign: 1
    # Static camber (inclination) of the rear left wheel, ISO sign: positive tilts the wheel top to
    #   the right (-y); unit: rad; allowed: [-0.5, 0.5]
    rear_left.camber: 0.0
    # Road-wheel angle of the rear left wheel per unit of its steering joint's position (a negative
    #   value mirrors a steering sign opposite to the vehicle frame); allowed: [-10, 10]
    rear_left.steering_scale: 1.0
    # Added to the rear left wheel's scaled steering position to give its road-wheel angle (the
    #   angle the joint reads when the wheel points straight ahead, negated); unit: rad; allowed:
    #   [-0.5, 0.5]
    rear_left.steering_offset: 0.0
    # Spin inertia of the rear left wheel (with what turns with it); 0 = unknown: its Fx is not
    #   observed; unit: kg m^2; allowed: [0, 1000]
    rear_left.inertia: 1.0
    # Whether the rear left wheel joint's JointState effort is its drive/brake torque at the wheel,
    #   N m (then its Fx is observed from I w' = T - R Fx); needs W.inertia; allowed: true or false
    rear_left.effort_is_torque: true
    # Sign of the rear left wheel's effort when it drives the car forward; allowed: one of 1, -1
    rear_left.effort_sign: 1
    # JointState name of the rear right wheel's rotation joint (velocity in rad/s); allowed: a
    #   string
    rear_right.joint: rear_right_wheel_joint
    # JointState name of the rear right wheel's steering joint (position in rad, positive steering
    #   left, about +z); empty: not steered; allowed: a string
    rear_right.steering_joint: ''
    # Effective rolling radius of the rear right wheel: omega * radius is its circumferential
    #   speed; unit: m; allowed: (0, 5]
    rear_right.radius: 0.3
    # Sign of the rear right wheel's joint velocity when it rolls forward; allowed: one of 1, -1
    rear_right.joint_sign: 1
    # Static camber (inclination) of the rear right wheel, ISO sign: positive tilts the wheel top
    #   to the right (-y); unit: rad; allowed: [-0.5, 0.5]
    rear_right.camber: 0.0
    # Road-wheel angle of the rear right wheel per unit of its steering joint's position (a
    #   negative value mirrors a steering sign opposite to the vehicle frame); allowed: [-10, 10]
    rear_right.steering_scale: 1.0
    # Added to the rear right wheel's scaled steering position to give its road-wheel angle (the
    #   angle the joint reads when the wheel points straight ahead, negated); unit: rad; allowed:
    #   [-0.5, 0.5]
    rear_right.steering_offset: 0.0
    # Spin inertia of the rear right wheel (with what turns with it); 0 = unknown: its Fx is not
    #   observed; unit: kg m^2; allowed: [0, 1000]
    rear_right.inertia: 1.0
    # Whether the rear right wheel joint's JointState effort is its drive/brake torque at the
    #   wheel, N m (then its Fx is observed from I w' = T - R Fx); needs W.inertia; allowed: true
    #   or false
    rear_right.effort_is_torque: true
    # Sign of the rear right wheel's effort when it drives the car forward; allowed: one of 1, -1
    rear_right.effort_sign: 1
    # Longest wait of a joint_states message for an IMU and an odometry sample at or after its
    #   stamp (steady clock); then it is decided with the samples there are (the latest held, or
    #   stale); unit: s; allowed: [0, 1]
    max_wait: 0.05
    # Publish the forces observed from the car's motion live (vehicle/, front_axle/, rear_axle/,
    #   W/observed_force); false saves their cost per cycle (see docs/benchmarks.md); allowed: true
    #   or false
    publish_observed_forces: true
    # Publish visualization_msgs/MarkerArray arrows of each wheel's Fx, Fy (from the force node's
    #   W/force) at its contact point on markers (read-only); allowed: true or false
    publish_markers: false
    # frame_id of the arrows: the vehicle frame, the odometry child frame whose origin the wheel
    #   positions are measured from; allowed: a string
    marker_frame: base_link
    # Arrow length per newton of force; unit: m/N; allowed: (0, 1]
    marker_scale: 0.0002
    # How often the arrows are published (read-only); unit: Hz; allowed: (0, 100]
    marker_rate: 10.0
tire_force_node:
  ros__parameters:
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
    # frame_id of the front_left/force outputs; allowed: a TF frame name of at most 256 characters:
    #   letters, digits, _ and / between names, no leading /
    front_left.frame_id: front_left
    # frame_id of the front_right/force outputs; allowed: a TF frame name of at most 256
    #   characters: letters, digits, _ and / between names, no leading /
    front_right.frame_id: front_right
    # frame_id of the rear_left/force outputs; allowed: a TF frame name of at most 256 characters:
    #   letters, digits, _ and / between names, no leading /
    rear_left.frame_id: rear_left
    # frame_id of the rear_right/force outputs; allowed: a TF frame name of at most 256 characters:
    #   letters, digits, _ and / between names, no leading /
    rear_right.frame_id: rear_right
    # magic_formula: Coefficient source: bakker1987 (load-dependent table) or fixed (the b*, c*,
    #   d*, e*, sh*, sv* parameters); allowed: one of bakker1987, fixed
    magic_formula.coefficients: bakker1987
    # magic_formula: Road friction scale: multiplies every peak D, keeps the slip stiffness; unit:
    #   dimensionless; allowed: (0, 3]
    magic_formula.friction_scale: 1.0
    # magic_formula: fixed set: stiffness factor B of Fx(kappa), per unit slip ratio; unit: per
    #   unit slip ratio; allowed: (0, 1e+09]
    magic_formula.bx: 18.433687525905302
    # magic_formula: fixed set: shape factor C of Fx(kappa); unit: dimensionless; allowed: (0, 4]
    magic_formula.cx: 1.65
    # magic_formula: fixed set: peak factor D of Fx(kappa), N; unit: N; allowed: [0, 1e+09]
    magic_formula.dx: 4235.2
    # magic_formula: fixed set: curvature factor E of Fx(kappa) (E <= 1); unit: dimensionless;
    #   allowed: [-1e+09, 1]
    magic_formula.ex: 0.614
    # magic_formula: fixed set: horizontal shift Sh of Fx(kappa), 1; unit: 1; allowed: [-1e+09,
    #   1e+09]
    magic_formula.shx: 0.0
    # magic_formula: fixed set: vertical shift Sv of Fx(kappa), N; unit: N; allowed: [-1e+09,
    #   1e+09]
    magic_formula.svx: 0.0
    # magic_formula: fixed set: stiffness factor B of -Fy(alpha), 1/rad; unit: 1/rad; allowed: (0,
    #   1e+09]
    magic_formula.by: 12.269243877189767
    # magic_formula: fixed set: shape factor C of -Fy(alpha); unit: dimensionless; allowed: (0, 4]
    magic_formula.cy: 1.3
    # magic_formula: fixed set: peak factor D of -Fy(alpha), N; unit: N; allowed: [0, 1e+09]
    magic_formula.dy: 3690.4
    # magic_formula: fixed set: curvature factor E of -Fy(alpha) (E <= 1); unit: dimensionless;
    #   allowed: [-1e+09, 1]
    magic_formula.ey: -0.709
    # magic_formula: fixed set: horizontal shift Sh of -Fy(alpha), rad; unit: rad; allowed:
    #   [-1e+09, 1e+09]
    magic_formula.shy: 0.0
    # magic_formula: fixed set: vertical shift Sv of -Fy(alpha), N; unit: N; allowed: [-1e+09,
    #   1e+09]
    magic_formula.svy: 0.0
    # magic_formula: fixed set: stiffness factor B of Mz(alpha), 1/rad; unit: 1/rad; allowed: (0,
    #   1e+09]
    magic_formula.bz: 11.881927067517562
    # magic_formula: fixed set: shape factor C of Mz(alpha); unit: dimensionless; allowed: (0, 4]
    magic_formula.cz: 2.4
    # magic_formula: fixed set: peak factor D of Mz(alpha), N*m; unit: N*m; allowed: [0, 1e+09]
    magic_formula.dz: 52.64
    # magic_formula: fixed set: curvature factor E of Mz(alpha) (E <= 1); unit: dimensionless;
    #   allowed: [-1e+09, 1]
    magic_formula.ez: -2.588
    # magic_formula: fixed set: horizontal shift Sh of Mz(alpha), rad; unit: rad; allowed: [-1e+09,
    #   1e+09]
    magic_formula.shz: 0.0
    # magic_formula: fixed set: vertical shift Sv of Mz(alpha), N*m; unit: N*m; allowed: [-1e+09,
    #   1e+09]
    magic_formula.svz: 0.0
    # dugoff: Longitudinal slip stiffness Ca (force per unit slip ratio), N; unit: N; allowed: (0,
    #   1e+09]
    dugoff.longitudinal_stiffness: 80000.0
    # dugoff: Cornering stiffness Cb, N/rad; unit: N/rad; allowed: (0, 1e+09]
    dugoff.cornering_stiffness: 26000.0
    # dugoff: Peak road friction coefficient at zero sliding speed; unit: dimensionless; allowed:
    #   (0, 3]
    dugoff.mu0: 0.83
    # dugoff: Friction reduction factor As: mu = mu0 * (1 - As * Vs), s/m; unit: s/m; allowed: [0,
    #   1]
    dugoff.friction_reduction: 0.0115
    # modified_dugoff: Longitudinal slip stiffness Ca (force per unit slip ratio), N; unit: N;
    #   allowed: (0, 1e+09]
    modified_dugoff.longitudinal_stiffness: 80000.0
    # modified_dugoff: Cornering stiffness Cb, N/rad; unit: N/rad; allowed: (0, 1e+09]
    modified_dugoff.cornering_stiffness: 26000.0
    # modified_dugoff: Peak road friction coefficient at zero sliding speed; unit: dimensionless;
    #   allowed: (0, 3]
    modified_dugoff.mu0: 0.83
    # modified_dugoff: Friction reduction factor As: mu = mu0 * (1 - As * Vs), s/m; unit: s/m;
    #   allowed: [0, 1]
    modified_dugoff.friction_reduction: 0.0115
    # modified_dugoff: g_x: constant part of the kappa^2 coefficient; unit: dimensionless; allowed:
    #   [-1e+09, 1e+09]
    modified_dugoff.gx_quadratic: 1.15
    # modified_dugoff: g_x: mu part of the kappa^2 coefficient; unit: dimensionless; allowed:
    #   [-1e+09, 1e+09]
    modified_dugoff.gx_quadratic_mu: 0.75
    # modified_dugoff: g_x: constant part of the |kappa| coefficient; unit: dimensionless; allowed:
    #   [-1e+09, 1e+09]
    modified_dugoff.gx_linear: 1.63
    # modified_dugoff: g_x: mu part of the |kappa| coefficient; unit: dimensionless; allowed:
    #   [-1e+09, 1e+09]
    modified_dugoff.gx_linear_mu: 0.75
    # modified_dugoff: g_x: value at zero slip (stiffness factor); unit: dimensionless; allowed:
    #   [0, 1e+09]
    modified_dugoff.gx_constant: 1.5
    # modified_dugoff: g_y: |tan(alpha)| coefficient is (mu - gy_linear); unit: dimensionless;
    #   allowed: [-1e+09, 1e+09]
    modified_dugoff.gy_linear: 1.6
    # modified_dugoff: g_y: value at zero slip angle (stiffness factor); unit: dimensionless;
    #   allowed: [0, 1e+09]
    modified_dugoff.gy_constant: 1.5
    # mf61: Tyre property file (.tir, FITTYP 61 or 62): the name of a shipped file
    #   (car_205_60R15.tir, van_185_80R14.tir, van_185_80R14_mf52.tir) or a path; allowed: a string
    mf61.tir_file: car_205_60R15.tir
    # mf61: Inflation pressure, Pa; 0 uses the INFLPRES of the file. Must lie in its [PRESMIN,
    #   PRESMAX]; unit: Pa; allowed: [0, 1e+08]
    mf61.pressure: 0.0
    # mf61: Road friction scale: multiplies LMUX and LMUY of the file (peak friction), keeps the
    #   slip stiffness; unit: dimensionless; allowed: (0, 3]
    mf61.friction_scale: 1.0
    # mf61: Side the tyre is mounted on: file (as measured, TYRESIDE), left or right; a side other
    #   than TYRESIDE mirrors the tyre; allowed: one of file, left, right
    mf61.tyre_side: file
    # mf61: Scaling factor LFZO (nominal (rated) load) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LFZO: -1.0
    # mf61: Scaling factor LCX (Fx shape factor) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LCX: -1.0
    # mf61: Scaling factor LMUX (Fx peak friction coefficient) of [SCALING_COEFFICIENTS]; -1 takes
    #   the file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LMUX: -1.0
    # mf61: Scaling factor LEX (Fx curvature factor) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LEX: -1.0
    # mf61: Scaling factor LKX (Fx slip stiffness) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LKX: -1.0
    # mf61: Scaling factor LHX (Fx horizontal shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LHX: -1.0
    # mf61: Scaling factor LVX (Fx vertical shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LVX: -1.0
    # mf61: Scaling factor LCY (Fy shape factor) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LCY: -1.0
    # mf61: Scaling factor LMUY (Fy peak friction coefficient) of [SCALING_COEFFICIENTS]; -1 takes
    #   the file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LMUY: -1.0
    # mf61: Scaling factor LEY (Fy curvature factor) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LEY: -1.0
    # mf61: Scaling factor LKY (Fy cornering stiffness) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LKY: -1.0
    # mf61: Scaling factor LKYC (Fy camber stiffness) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LKYC: -1.0
    # mf61: Scaling factor LKZC (Mz camber stiffness) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LKZC: -1.0
    # mf61: Scaling factor LHY (Fy horizontal shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LHY: -1.0
    # mf61: Scaling factor LVY (Fy vertical shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LVY: -1.0
    # mf61: Scaling factor LTR (peak of pneumatic trail) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LTR: -1.0
    # mf61: Scaling factor LRES (offset of residual torque) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LRES: -1.0
    # mf61: Scaling factor LXAL (alpha influence on Fx) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LXAL: -1.0
    # mf61: Scaling factor LYKA (kappa influence on Fy) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LYKA: -1.0
    # mf61: Scaling factor LVYKA (kappa-induced Fy) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LVYKA: -1.0
    # mf61: Scaling factor LS (moment arm of Fx) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LS: -1.0
    # mf61: Scaling factor LMX (overturning moment) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LMX: -1.0
    # mf61: Scaling factor LVMX (Mx vertical shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LVMX: -1.0
    # mf61: Scaling factor LMY (rolling resistance moment) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LMY: -1.0
    # mf61: Scaling factor LMUV (speed decay of friction) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf61.LMUV: -1.0
    # mf52: Tyre property file (.tir, FITTYP 6 or 21, or PROPERTY_FILE_FORMAT PAC2002): the name of
    #   a shipped file (car_205_60R15.tir, van_185_80R14.tir, van_185_80R14_mf52.tir) or a path;
    #   allowed: a string
    mf52.tir_file: van_185_80R14_mf52.tir
    # mf52: Road friction scale: multiplies LMUX and LMUY of the file (peak friction), keeps the
    #   slip stiffness; unit: dimensionless; allowed: (0, 3]
    mf52.friction_scale: 1.0
    # mf52: Side the tyre is mounted on: file (as measured, TYRESIDE), left or right; a side other
    #   than TYRESIDE mirrors the tyre; allowed: one of file, left, right
    mf52.tyre_side: file
    # mf52: Scaling factor LFZO (nominal (rated) load) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LFZO: -1.0
    # mf52: Scaling factor LCX (Fx shape factor) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LCX: -1.0
    # mf52: Scaling factor LMUX (Fx peak friction coefficient) of [SCALING_COEFFICIENTS]; -1 takes
    #   the file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LMUX: -1.0
    # mf52: Scaling factor LEX (Fx curvature factor) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LEX: -1.0
    # mf52: Scaling factor LKX (Fx slip stiffness) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LKX: -1.0
    # mf52: Scaling factor LHX (Fx horizontal shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LHX: -1.0
    # mf52: Scaling factor LVX (Fx vertical shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LVX: -1.0
    # mf52: Scaling factor LCY (Fy shape factor) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LCY: -1.0
    # mf52: Scaling factor LMUY (Fy peak friction coefficient) of [SCALING_COEFFICIENTS]; -1 takes
    #   the file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LMUY: -1.0
    # mf52: Scaling factor LEY (Fy curvature factor) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LEY: -1.0
    # mf52: Scaling factor LKY (Fy cornering stiffness) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LKY: -1.0
    # mf52: Scaling factor LKYC (Fy camber stiffness) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LKYC: -1.0
    # mf52: Scaling factor LKZC (Mz camber stiffness) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LKZC: -1.0
    # mf52: Scaling factor LHY (Fy horizontal shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LHY: -1.0
    # mf52: Scaling factor LVY (Fy vertical shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LVY: -1.0
    # mf52: Scaling factor LTR (peak of pneumatic trail) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LTR: -1.0
    # mf52: Scaling factor LRES (offset of residual torque) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LRES: -1.0
    # mf52: Scaling factor LXAL (alpha influence on Fx) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LXAL: -1.0
    # mf52: Scaling factor LYKA (kappa influence on Fy) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LYKA: -1.0
    # mf52: Scaling factor LVYKA (kappa-induced Fy) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LVYKA: -1.0
    # mf52: Scaling factor LS (moment arm of Fx) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LS: -1.0
    # mf52: Scaling factor LMX (overturning moment) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LMX: -1.0
    # mf52: Scaling factor LVMX (Mx vertical shift) of [SCALING_COEFFICIENTS]; -1 takes the file's
    #   value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LVMX: -1.0
    # mf52: Scaling factor LMY (rolling resistance moment) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LMY: -1.0
    # mf52: Scaling factor LMUV (speed decay of friction) of [SCALING_COEFFICIENTS]; -1 takes the
    #   file's value; unit: dimensionless; allowed: [0, 100] or -1
    mf52.LMUV: -1.0
    # linear: Cornering stiffness C_alpha: -dFy/dalpha, N/rad; unit: N/rad; allowed: (0, 1e+09]
    linear.cornering_stiffness: 26000.0
    # linear: Lateral force F0 at zero slip angle (wheel frame y), N; unit: N; allowed: [-1e+09,
    #   1e+09]
    linear.lateral_offset: 0.0
    # linear: Slip stiffness C_kappa: dFx/dkappa, N; unit: N; allowed: (0, 1e+09]
    linear.longitudinal_stiffness: 80000.0
