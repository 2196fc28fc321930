# npst daemon configuration. Every key is optional; unknown keys, wrong types and out-of-range
# values stop the daemon at start with a message naming the key. Units: metres, seconds, radians.
# Any key can be set on the command line too, validated the same way:
#   npst daemon --set control.watchdog_timeout_s=0.2     npst config show [--config FILE] [--set ...]
# Mode-scoped (MODE_SECTIONS in service/config.py): robot.* but name and model, policy, the operator keys
# of command and control, and the control process's keys are read by the Panda's teleop mode only; paint
# by TEO's paint mode, iron by its iron mode, cgda and teo by both TEO modes. In another mode they are
# ignored (with a warning), not validated.

zenoh:
  mode: peer                        # embedded peer: no router needed on one machine
  listen: ["tcp/127.0.0.1:7447"]    # clients connect here; use tcp/0.0.0.0:7447 to accept other hosts
  connect: []                       # e.g. ["tcp/ROUTER_HOST:7447"] to join a zenohd router network
  multicast_scouting: false
  key_prefix: npst                  # keys are <key_prefix>/<robot>/{cmd,state,style,events,alive,operator/*}
  config_file: null                 # Zenoh's own JSON5 config (TLS, mTLS, access control): config/zenoh/*.json5;
                                    # what it sets wins over mode/listen/connect/multicast_scouting left as here
  cmd_max_rate_hz: 2000.0           # Zenoh downsampling of incoming cmd puts, per link (flood drop before Python)
  max_message_bytes: 1048576        # Zenoh refuses larger messages on receipt (transport/link/rx/max_message_size)
  style_queue: 16                   # style queries waiting; more are dropped unanswered (the querier times out)
  duplicate_check_s: 1.0            # look this long for a daemon already serving the robot name; 0: don't
  close_timeout_s: 2.0              # longest wait at shutdown for the thread answering queries

robot:
  name: panda
  model: panda
  home: [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]
  joints:                           # Franka Panda datasheet limits
    lower: [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]
    upper: [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]
    max_velocity: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
    max_acceleration: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]
    max_jerk: [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]  # the joint brake after a fault
    margin: 0.05                    # rad kept clear of each position limit
    at_rest_speed: 0.05             # rad/s: after a fault the arm counts as at rest below this on every joint
    brake_share: 0.9                # share of max_acceleration and max_jerk the joint brake uses after a fault
  cartesian:                        # Panda Cartesian limits; Ruckig never exceeds them
    max_velocity: 1.7
    max_acceleration: 13.0
    max_jerk: 6500.0
    hint_velocity_share: 0.95       # share of max_velocity an operator velocity hint may reach
    wall_deceleration_share: 0.5    # share of max_acceleration assumed for braking before a workspace wall
    target_deceleration_share: 0.5  # share of max_acceleration assumed for braking before the target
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
  max_age_s: null                   # reject commands whose stamp is older than this (reason late); null: off
  seq_reset_s: 1.0                  # a lower seq than the sender's last is rejected unless it was silent this long
  max_rate_hz: 2000.0               # commands per second the inbox reads; the rest: reason rate_limited

control:
  physics_rate_hz: 1000             # 1000 or 500
  state_rate_hz: 100                # state messages per second
  watchdog_timeout_s: 0.1           # stale-command stop, as MoveIt Servo
  require_operator: false           # true: no live operator token (the active one, below) halts the arm
  operator_policy: any              # any | exclusive (first live operator keeps control until its token goes)
                                    # | takeover (any live operator's command takes control); else not_operator
  fault_exit_after_s: 2.0           # after a fault: brake to rest, withdraw alive, exit non-zero this much later
  tick_stats_window: 5000           # ticks in the tick_us percentiles of the state message
  isolation: process                # process: the 1 kHz loop, robot and style stage in a control process of their
                                    # own (Zenoh, publishing, recording cannot delay it) | thread: all in one process
  process_start_timeout_s: 180.0    # longest wait for the control process to load the robot and the style policies
  process_stop_timeout_s: 5.0       # longest wait for it to stop cleanly before it is terminated
  process_reply_timeout_s: 2.0      # longest wait for its answer to a style request (the querier gets an error)
  process_link_period_s: 0.005      # how often it hands events, style changes and policy steps to the daemon
  realtime_priority: 10             # SCHED_FIFO priority of the control process's threads (0: ordinary scheduling;
                                    # needs CAP_SYS_NICE or an rtprio limit, else ordinary, with an info event)
  cpus: []                          # CPUs of the control process, e.g. [3]; the daemon and its policy worker on the
                                    # others ([]: the operating system places them)
  wait: sleep                       # sleep | spin: busy-wait each tick (warm caches, shorter ticks; needs cpus)
  thread_stop_timeout_s: 5.0        # longest wait at shutdown for each thread (control, I/O)
  planner_stop_timeout_s: 10.0      # longest wait at shutdown for OET's planner thread (paint, iron)

policy:
  style: none                       # style at start: none, angry, happy, calm, sad
  strength: 1.0                     # 0 = operator's target, 1 = the style policy's output
  rate_hz: 10.0
  window_s: 5.0
  weights_dir: policies/weights
  styles: [angry, happy, calm, sad]
  max_offset_m: 0.1                 # a policy target farther from the operator's (or NaN) falls back to it
  step_timeout_s: 1.0               # longest wait for one policy step; a later answer is dropped by its id
  worker_start_timeout_s: 120.0     # longest wait for the policy worker process to load; styles off after
  worker_stop_timeout_s: 5.0        # longest wait at shutdown for the policy thread, then the worker process
  worker_prewarm_ms: 3.0            # the worker wakes this long before the step it expects, warms, polls; 0: off
  intent_seed: 0                    # seed of the random intent of policies trained with one (plus each style's index)
  rest:                             # the style fades out while the operator holds still, back in when it moves
    enabled: false                  # off by default (README: "At rest the style can fade out"); true: on
    still_mm_s: 2.0                 # operator mean speed at or below which the style is gone
    moving_mm_s: 10.0               # ... at or above which it is whole (linear between)
    window_s: 0.5                   # the operator's speed is its mean over this long
    fade_s: 1.0                     # a whole fade (out or in) takes at least this long

recording:
  enabled: true
  directory: recordings
  rate_hz: 50.0
  trail_seconds: 5.0                # history shown in the Trails view
  flush_interval_s: 0.4             # a SIGKILL loses at most about twice this of the recording
  flush_timeout_s: 5.0              # longest wait for an unreachable live viewer at a flush
  rotate_after_s: 600.0             # new segment file every 10 min of sim time: bounded index and memory
  max_total_mb: 10000.0             # retention: delete the oldest .rrd files in the directory beyond this; 0: off
  max_age_h: 0.0                    # retention: delete .rrd files older than this (never the one written); 0: off
  min_free_mb: 200.0                # below this much free disk, recording stops (error event); control goes on
