import numpy as np

from service.config import DaemonConfig
from service.teleop.state import Status
from tests.helpers import build_loop, packed


def drive(loop, wall, seconds, target=None):
    """Tick for ``seconds`` of simulated time with wall time advancing alongside; returns the new wall time."""
    for _ in range(round(seconds / loop.dt)):
        if target is not None:
            loop.inbox.offer(packed(target(wall)), "", received=wall)
        loop.tick(wall)
        wall += loop.dt
    return wall


def test_tracks_a_command_then_watchdog_stops_and_a_fresh_command_resumes():
    loop = build_loop()
    assert loop.status == Status.IDLE
    goal = np.array([0.55, 0.1, 0.45])
    wall = drive(loop, 1000.0, 1.5, target=lambda _: goal)
    assert loop.status == Status.TRACKING
    assert np.linalg.norm(loop.robot.tool_position() - goal) < 0.003

    moving = lambda w: np.array([0.5, 0.2 * np.sin(3 * (w - 1000.0)), 0.45])
    wall = drive(loop, wall, 0.5, target=moving)
    wall = drive(loop, wall, 0.6)  # operator goes silent
    assert loop.status == Status.STALE
    assert loop.smoother.at_rest
    kinds = [e.kind for e in loop.events.drain()]
    assert "watchdog" in kinds
    wall = drive(loop, wall, 0.3)
    resting = loop.robot.tool_position().copy()
    assert np.linalg.norm(resting - loop.smoother.position) < 0.003
    wall = drive(loop, wall, 0.3)
    assert np.linalg.norm(loop.robot.tool_position() - resting) < 5e-4

    wall = drive(loop, wall, 1.0, target=lambda _: goal)
    assert loop.status == Status.TRACKING
    assert np.linalg.norm(loop.robot.tool_position() - goal) < 0.003


def test_adversarial_targets_never_break_joint_or_workspace_limits():
    config = DaemonConfig()
    loop = build_loop(config)
    rng = np.random.default_rng(7)
    joints = config.robot.joints
    lower, upper = np.array(joints.lower), np.array(joints.upper)
    vmax = np.array(joints.max_velocity)
    box_low, box_high = np.array(config.robot.workspace.min), np.array(config.robot.workspace.max)
    wall = 0.0
    worst_ee_excursion = 0.0
    for step in range(4000):
        if step % 3 == 0:  # extremes, far outside the box, random velocities
            target = rng.choice([-5.0, 5.0], 3) if rng.random() < 0.5 else rng.uniform(-1, 1.5, 3)
            loop.inbox.offer(packed(target.tolist(), vel=rng.uniform(-9, 9, 3).tolist()), "", received=wall)
        loop.tick(wall)
        wall += loop.dt
        q, dq = loop.robot.joint_positions(), loop.robot.joint_velocities()
        assert np.all(q >= lower) and np.all(q <= upper), f"joint limit broken at step {step}: {q}"
        assert np.all(np.abs(dq) <= vmax), f"velocity limit broken at step {step}: {dq}"
        ee = loop.robot.tool_position()
        excursion = max(float(np.max(box_low - ee)), float(np.max(ee - box_high)), 0.0)
        worst_ee_excursion = max(worst_ee_excursion, excursion)
        assert np.all(loop.smoother.position >= box_low) and np.all(loop.smoother.position <= box_high)
    assert worst_ee_excursion < 0.01, f"end effector left the workspace by {worst_ee_excursion * 1000:.1f} mm"


def test_required_operator_halts_without_a_token():
    config = DaemonConfig()
    config.control.require_operator = True
    loop = build_loop(config)
    goal = [0.55, 0.1, 0.45]
    drive(loop, 0.0, 0.2, target=lambda _: goal)
    assert loop.status == Status.NO_OPERATOR
    loop.inbox.operator_joined("npst/panda/operator/a")
    drive(loop, 0.2, 0.2, target=lambda _: goal)
    assert loop.status == Status.TRACKING
    loop.inbox.operator_left("npst/panda/operator/a")
    drive(loop, 0.4, 0.05, target=lambda _: goal)
    assert loop.status == Status.NO_OPERATOR


def test_latency_is_measured_from_the_command_stamp():
    loop = build_loop()
    # 4 ms in transit by the wall clocks, then 1 ms in the inbox by the monotonic clock
    loop.inbox.offer(packed([0.5, 0.0, 0.4], stamp=99.995, seq=1), "", received=7.0, received_wall=99.999)
    loop.tick(7.001)
    assert abs(loop.latencies[-1] - 0.005) < 1e-9
    loop.tick(7.002)
    assert len(loop.latencies) == 1


def test_runs_at_500_hz_when_configured():
    config = DaemonConfig()
    config.control.physics_rate_hz = 500
    loop = build_loop(config)
    assert loop.dt == 0.002 and loop.robot.timestep == 0.002
    goal = np.array([0.5, -0.1, 0.5])
    drive(loop, 0.0, 1.5, target=lambda _: goal)
    assert loop.status == Status.TRACKING
    assert np.linalg.norm(loop.robot.tool_position() - goal) < 0.003


def test_an_internal_error_holds_the_arm_and_reports_a_fault():
    import threading
    import time

    loop = build_loop()
    loop.inbox.offer(packed([0.55, 0.1, 0.45]), "")

    def broken(_target):
        raise RuntimeError("simulated IK bug")

    loop.ik.step = broken
    stop = threading.Event()
    runner = threading.Thread(target=loop.run, args=(stop,))
    runner.start()
    time.sleep(0.3)
    held = loop.robot.joint_positions()
    time.sleep(0.2)
    stop.set()
    runner.join()
    assert loop.ticks > 100  # still simulating after the fault
    assert np.allclose(loop.robot.joint_positions(), held, atol=1e-3)
    events = [(e.kind, e.message) for e in loop.events.drain()]
    assert events == [("status", "idle -> tracking"),
                      ("error", "fault, braking the arm to rest: control tick failed: RuntimeError('simulated IK bug')"),
                      ("status", "tracking -> fault")]
    assert loop.fault_reason == "control tick failed: RuntimeError('simulated IK bug')"
    assert loop.status == loop.latest_snapshot.status == Status.STOPPED


def test_the_paced_run_tracks_in_real_time_and_ends_stopped_with_its_figures_in_the_last_snapshot():
    import threading
    import time

    loop = build_loop()
    time.sleep(0.2)  # built, then made ready: that wait is no overrun and does not lower the real-time factor
    stop = threading.Event()
    runner = threading.Thread(target=loop.run, args=(stop,))
    runner.start()
    goal = [0.55, 0.1, 0.45]
    deadline = time.monotonic() + 1.0
    while time.monotonic() < deadline:
        loop.inbox.offer(packed(goal), "")  # received now, on the clock the loop ticks with
        time.sleep(0.01)
    tracking = loop.status
    stop.set()
    runner.join()
    assert tracking == Status.TRACKING
    assert np.linalg.norm(loop.robot.tool_position() - goal) < 0.01
    assert 800 <= loop.ticks <= 1100 and loop.ticks == loop.pacing.clock.ticks
    last = loop.latest_snapshot
    assert last.status == Status.STOPPED and not loop.faulted
    assert last.overruns == loop.overruns == loop.pacing.overruns
    assert last.real_time_factor == loop.real_time_factor > 0.8
    assert last.command_age < 0.1  # the paced tick reads the monotonic clock itself


def test_latency_log_hands_each_latency_out_once_and_stays_bounded():
    from service.teleop.loop import LatencyLog

    log = LatencyLog(size=5)
    for value in range(3):
        log.add(float(value))
    assert log.since(0) == ([0.0, 1.0, 2.0], 3)
    assert log.since(2) == ([2.0], 3)
    for value in range(3, 20):
        log.add(float(value))
    assert len(log) == 5 and log.count == 20
    assert log.since(3) == ([15.0, 16.0, 17.0, 18.0, 19.0], 20)  # older ones are gone
    assert log.since(18) == ([18.0, 19.0], 20)


def test_wall_clock_steps_neither_disable_the_watchdog_nor_trip_it():
    config = DaemonConfig()
    config.command.max_age_s = 0.5
    loop = build_loop(config)
    goal = [0.55, 0.05, 0.45]
    clocks = {"mono": 50.0, "wall": 1.7e9}

    def run(seconds, send=True, sender_offset=0.0):
        for _ in range(round(seconds / loop.dt)):
            if send:
                loop.inbox.offer(packed(goal, stamp=clocks["wall"] + sender_offset), "", received=clocks["mono"],
                                 received_wall=clocks["wall"])
            loop.tick(clocks["mono"])
            clocks["mono"] += loop.dt
            clocks["wall"] += loop.dt

    run(0.5)
    assert loop.status == Status.TRACKING
    clocks["wall"] += 3600.0  # the receiver's clock jumps forward; senders stamping with it are on time
    run(0.3)
    assert loop.status == Status.TRACKING and loop.inbox.rejected == 0
    clocks["wall"] -= 7200.0  # and back, past where it was: the watchdog still trips on time
    run(0.3)
    run(0.15, send=False)
    assert loop.status == Status.STALE
    run(0.3, sender_offset=-2.0)  # a sender whose stamps are 2 s old: late, rejected, the arm stays stopped
    assert loop.status == Status.STALE
    assert loop.inbox.rejected_by_reason == {"late": 300}


def _joint_accelerations_while(loop, ticks):
    velocities = []
    for _ in range(ticks):
        loop.hold_on_fault()
        velocities.append(loop.robot.joint_velocities().copy())
    return np.abs(np.diff(np.array(velocities), axis=0) / loop.dt).max(axis=0)


def test_a_fault_brakes_a_fast_arm_within_the_joint_limits_even_when_the_ik_fails():
    loop = build_loop()
    drive(loop, 0.0, 0.25, target=lambda _: [0.7, 0.35, 0.3])
    assert np.abs(loop.robot.joint_velocities()).max() > 0.5  # moving fast

    def broken(_target):
        raise RuntimeError("simulated IK bug")

    loop.ik.step = broken
    loop.fault("test")
    assert loop.status == Status.FAULT
    peak = _joint_accelerations_while(loop, 1500)
    limits = np.array(loop.config.robot.joints.max_acceleration)
    assert np.all(peak <= limits * 1.1), f"braking {peak} against limits {limits}"
    assert loop.at_rest
    kinds = [e.kind for e in loop.events.drain()]
    assert "error" in kinds and "status" in kinds


def test_a_fault_with_a_working_pipeline_brakes_through_ruckig_within_cartesian_limits():
    loop = build_loop()
    drive(loop, 0.0, 0.25, target=lambda _: [0.7, 0.35, 0.3])
    loop.fault("another thread failed")
    setpoints = []
    for _ in range(1500):
        loop.hold_on_fault()
        setpoints.append(loop.smoother.position.copy())
    acceleration = np.diff(np.array(setpoints), n=2, axis=0) / loop.dt ** 2
    assert np.abs(acceleration).max() <= loop.config.robot.cartesian.max_acceleration * 1.01
    assert loop._joint_brake is None and loop.smoother.at_rest and loop.at_rest
