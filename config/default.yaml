# npst daemon configuration. Every key is optional; unknown keys, wrong types and out-of-range
# values stop the daemon at start with a message naming the key. Units: metres, seconds, radians.

zenoh:
  mode: peer                        # embedded peer: no router needed on one machine
  listen: ["tcp/127.0.0.1:7447"]    # clients connect here; use tcp/0.0.0.0:7447 to accept other hosts
  connect: []                       # e.g. ["tcp/ROUTER_HOST:7447"] to join a zenohd router network
  multicast_scouting: false
  key_prefix: npst                  # keys are <key_prefix>/<robot>/{cmd,state,style,events,alive,operator/*}

robot:
  name: panda
  model: panda
  home: [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]
  joints:                           # Franka Panda datasheet limits
    lower: [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]
    upper: [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]
    max_velocity: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
    max_acceleration: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]
    margin: 0.05                    # rad kept clear of each position limit
  cartesian:                        # Panda Cartesian limits; Ruckig never exceeds them
    max_velocity: 1.7
    max_acceleration: 13.0
    max_jerk: 6500.0
  workspace:                        # the end effector never leaves this box (base frame)
    min: [0.25, -0.45, 0.15]
    max: [0.75, 0.45, 0.75]
  ik:
    damping: 0.05
    position_gain: 1.0
    orientation_weight: 0.3
    posture_gain: 0.5
    velocity_scale: 0.9             # share of the joint velocity/acceleration limits the IK may use
  actuators:
    stiffness: 4000.0
    damping: 400.0
  use_menagerie: false              # load MuJoCo Menagerie's detailed Panda when cached locally

command:
  max_payload_bytes: 4096
  out_of_workspace: clamp           # clamp | reject
  max_target_speed: 1.5             # m/s, operator velocity hints are clipped to this
  velocity_filter: 0.3              # smoothing of the velocity estimated from consecutive commands

control:
  physics_rate_hz: 1000             # 1000 or 500
  state_rate_hz: 100                # state messages per second
  watchdog_timeout_s: 0.1           # stale-command stop, as MoveIt Servo
  require_operator: false           # true: no live operator token halts the arm
  tick_stats_window: 5000

policy:
  style: none                       # style at start: none, angry, happy, calm, sad
  strength: 1.0                     # 0 = operator's target, 1 = the style policy's output
  rate_hz: 10.0
  window_s: 5.0
  weights_dir: policies/weights
  styles: [angry, happy, calm, sad]

recording:
  enabled: true
  directory: recordings
  rate_hz: 50.0
  trail_seconds: 5.0                # history shown in the Trails view
  flush_interval_s: 1.0
  flush_timeout_s: 5.0              # longest wait for an unreachable live viewer at a flush
  rotate_after_s: 600.0             # new segment file every 10 min of sim time: bounded index and memory
