"""Benchmarks: ``npst bench latency`` and ``npst bench loop`` (numbers printed, never asserted)."""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable

import msgpack
import numpy as np
import zenoh

from clients.api import client_config, free_local_endpoint
from clients.daemon_process import DaemonProcess
from clients.teleop import ShapeSpec, shape_trajectory
from service.config import ConfigError, DaemonConfig, load_config


def _percentiles(values: list[float], scale: float = 1e3) -> dict[str, float]:
    array = np.asarray(values) * scale
    return {"p50": float(np.percentile(array, 50)), "p99": float(np.percentile(array, 99)),
            "max": float(array.max()), "n": len(array)}


def _format(name: str, stats: dict[str, float], unit: str) -> str:
    return f"  {name:<34} p50 {stats['p50']:8.3f}  p99 {stats['p99']:8.3f}  max {stats['max']:8.3f} {unit}  (n={stats['n']})"


# --- latency ------------------------------------------------------------------------------
def raw_zenoh_latency(seconds: float, rate_hz: float = 100.0) -> list[float]:
    """Put-to-callback latency between two sessions on loopback, same payload shape as a command."""
    endpoint = free_local_endpoint()
    latencies: list[float] = []
    with zenoh.open(client_config([], [endpoint])) as receiver, zenoh.open(client_config([endpoint])) as sender:
        subscriber = receiver.declare_subscriber(
            "bench/raw", lambda s: latencies.append(time.time() - msgpack.unpackb(s.payload.to_bytes())["stamp"]))
        time.sleep(0.5)
        publisher = sender.declare_publisher("bench/raw")
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            publisher.put(msgpack.packb({"pos": [0.5, 0.0, 0.4], "seq": len(latencies), "stamp": time.time()}))
            time.sleep(1.0 / rate_hz)
        time.sleep(0.2)
        publisher.undeclare()
        subscriber.undeclare()
    return latencies


def daemon_latency(seconds: float, config: str | None, rate_hz: float = 100.0) -> list[float]:
    """Command stamp to the control tick that first tracks it, read back from the daemon's state."""
    with DaemonProcess(config=config) as daemon, daemon.client() as client:
        client.become_operator("bench")
        trajectory = shape_trajectory("circle", ShapeSpec(speed=0.1))
        by_seq: dict[int, float] = {}
        client.state(timeout=5.0)
        start = time.monotonic()
        while time.monotonic() - start < seconds:
            client.send(trajectory(time.monotonic() - start))
            time.sleep(1.0 / rate_hz)
            state = client.state()
            if state.get("last_seq") is not None and state.get("last_latency") is not None:
                by_seq[state["last_seq"]] = state["last_latency"]
        return list(by_seq.values())


def bench_latency(seconds: float, config: str | None) -> int:
    control_period = 1.0 / (load_config(config).control.physics_rate_hz if config else DaemonConfig().control.physics_rate_hz)
    print(f"npst bench latency: {seconds:.0f} s per phase, commands at 100 Hz over Zenoh on loopback")
    raw = _percentiles(raw_zenoh_latency(seconds))
    daemon_values = daemon_latency(seconds, config)
    if not daemon_values:
        print("  the daemon reported no latencies")
        return 1
    daemon = _percentiles(daemon_values)
    print(_format("raw Zenoh put -> callback", raw, "ms"))
    print(_format("daemon command -> set-point", daemon, "ms"))
    added = daemon["p99"] - raw["p99"]
    print(f"  ratio daemon/raw: p50 {daemon['p50'] / raw['p50']:.2f}x, p99 {daemon['p99'] / raw['p99']:.2f}x")
    verdict = "meets" if added <= control_period * 1e3 else "MISSES"
    print(f"  added at p99: {added:.3f} ms vs one control period {control_period * 1e3:.3f} ms "
          f"({added / (control_period * 1e3):.2f} periods) -> {verdict} the target")
    print("  (the phases run one after the other; npst bench loop measures both at once, at 1 kHz)")
    return 0


# --- loop ---------------------------------------------------------------------------------
LOOP_COMMAND_RATE_HZ = 1000.0  # the command stream the targets are set for
TICK_P99_TARGET = 1.5  # tick p99 at most this many times the core's p99
OVERRUN_TARGET = 0.001  # overruns at most this share of ticks


def _core_times(config: DaemonConfig, seconds: float, paced: bool, results) -> None:
    """In a process of its own: the irreducible core of a tick (one Ruckig update towards a moving
    target, one IK solve, one ``mj_step``) back to back, or ``paced`` by the loop's own clock (sleeping
    or spinning to each deadline, as ``control.wait`` says), on the loop's CPUs where ``control.cpus``
    names them; every iteration's seconds, the wait not counted."""
    from service.pacing import RealTimeClock
    from service.robots.ik import DifferentialIK  # only the baseline's process loads the robot
    from service.robots.panda import MujocoPanda
    from service.teleop.placement import place_process
    from service.teleop.smoother import CartesianSmoother

    dt = 1.0 / config.control.physics_rate_hz
    robot = MujocoPanda(config.robot, dt)
    ik = DifferentialIK(robot.model, robot.tcp_site_id, config.robot.joints, config.robot.ik, dt, config.robot.home)
    smoother = CartesianSmoother(config.robot.cartesian, config.robot.workspace, dt)
    smoother.reset(robot.tool_position())
    trajectory = shape_trajectory("figure8", ShapeSpec(speed=0.15))
    times: list[float] = []
    if config.control.cpus:  # where the daemon's loop will run
        place_process(set(config.control.cpus))
    clock = RealTimeClock(dt, spin=config.control.spins) if paced else None
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        if clock is not None:
            clock.wait()
        target = trajectory(len(times) * dt)
        began = time.perf_counter()
        smoother.track(target, np.zeros(3))
        q = ik.step(smoother.step())
        robot.command(q, ik.dq)
        robot.step()
        times.append(time.perf_counter() - began)
    results.put(times)


def _placement(config: DaemonConfig) -> str:
    control = config.control
    where = f"control process on CPUs {control.cpus}" if control.cpus else "CPUs chosen by the OS"
    return f"{where}, waiting by {control.wait}"


def core_baseline(config: DaemonConfig, seconds: float, paced: bool = False) -> np.ndarray:
    import multiprocessing

    context = multiprocessing.get_context("spawn")
    results = context.Queue()
    process = context.Process(target=_core_times, args=(config, seconds, paced, results), name="npst-bench-core")
    process.start()
    times = results.get(timeout=seconds + 120.0)
    process.join()
    return np.asarray(times)


def _put_at_rate(rate_hz: float, seconds: float, put: Callable[[int], None]) -> int:
    """Call ``put(n)`` for n = 0, 1, ... every ``1 / rate_hz`` s for ``seconds`` (late calls are not
    skipped, the next ones catch up); the number of calls."""
    period, sent = 1.0 / rate_hz, 0
    start = time.monotonic()
    while (now := time.monotonic()) - start < seconds:
        put(sent)
        sent += 1
        wake = start + sent * period
        if wake > now:
            time.sleep(wake - now)
    return sent


def _stream_commands(endpoints: list[str], keys: list[str], rate_hz: float, seconds: float, ready, go) -> None:
    """In a process of its own: stamped commands at ``rate_hz`` (a figure-eight), each put on every key."""
    trajectory = shape_trajectory("figure8", ShapeSpec(speed=0.15))
    with zenoh.open(client_config(endpoints)) as session:
        publishers = [session.declare_publisher(key) for key in keys]
        time.sleep(0.5)  # the peers' subscriptions reach this session
        ready.release()
        go.wait()
        start = time.monotonic()

        def put(index: int) -> None:
            payload = msgpack.packb({"pos": trajectory(time.monotonic() - start).tolist(), "seq": index + 1,
                                     "stamp": time.time()})
            for publisher in publishers:
                publisher.put(payload)

        _put_at_rate(rate_hz, seconds, put)
        for publisher in publishers:
            publisher.undeclare()


def _receive_raw(endpoint: str, key: str, ready, stop, results) -> None:
    """In a process of its own: (arrival monotonic, put-to-callback seconds, seq) of every sample on ``key``."""
    arrivals: list[tuple[float, float, int]] = []

    def on_sample(sample) -> None:
        message = msgpack.unpackb(sample.payload.to_bytes())
        arrivals.append((time.monotonic(), time.time() - message["stamp"], message["seq"]))

    with zenoh.open(client_config([], [endpoint])) as session:
        subscriber = session.declare_subscriber(key, on_sample)
        ready.release()
        stop.wait()
        subscriber.undeclare()
    results.put(arrivals)


class CommandStream:
    """A sender process streaming stamped commands at ``rate_hz`` to the daemon and, the same puts, to a
    plain Zenoh session in a receiver process: raw Zenoh's latency, measured under the same load."""

    RAW_KEY = "bench/raw"

    def __init__(self, daemon_endpoint: str, daemon_key: str, rate_hz: float, seconds: float) -> None:
        import multiprocessing

        context = multiprocessing.get_context("spawn")
        raw_endpoint = free_local_endpoint()
        self._ready, self._go, self._stop = context.Semaphore(0), context.Event(), context.Event()
        self._results = context.Queue()
        self._receiver = context.Process(target=_receive_raw, name="npst-bench-raw",
                                         args=(raw_endpoint, self.RAW_KEY, self._ready, self._stop, self._results))
        self._sender = context.Process(target=_stream_commands, name="npst-bench-sender",
                                       args=([daemon_endpoint, raw_endpoint], [daemon_key, self.RAW_KEY], rate_hz,
                                             seconds, self._ready, self._go))

    def start(self) -> None:
        self._receiver.start()
        if not self._ready.acquire(timeout=60.0):
            raise RuntimeError("the raw receiver did not start within 60 s")
        self._sender.start()
        if not self._ready.acquire(timeout=60.0):
            raise RuntimeError("the command sender did not connect within 60 s")
        self._go.set()

    def stop(self) -> list[tuple[float, float, int]]:
        """End the stream; the raw receiver's (arrival, latency, seq) of every command."""
        if self._sender.is_alive():
            self._sender.terminate()
        self._sender.join()
        self._stop.set()
        arrivals = self._results.get(timeout=30.0) if self._receiver.is_alive() else []
        self._receiver.join()
        return arrivals


def _measure_phase(control, seconds: float, period: float) -> dict:
    """Every tick's compute time and every command's latency during ``seconds`` (read once a second,
    so neither ring wraps between reads), and the overruns."""
    ticks: list[float] = []
    latencies: dict[int, float] = {}  # seq -> command stamp to the tick that used it
    tick_count, latency_count = control.tick_times.ring.count, control.latencies.ring.count
    overruns_before, steps_before = control.snapshot().overruns, control.stage.steps
    begin = time.monotonic()
    end = begin + seconds
    while (left := end - time.monotonic()) > 0:
        time.sleep(min(1.0, left))
        new_ticks, tick_count = control.tick_times.ring.since(tick_count)
        new_latencies, seqs, latency_count = control.latencies.since_with_seqs(latency_count)
        ticks.extend(new_ticks.tolist())
        latencies.update(zip(seqs.astype(int).tolist(), new_latencies.tolist()))
    snapshot = control.snapshot()
    long_ticks = int(np.sum(np.asarray(ticks) > period)) if ticks else 0
    return {"window": (begin, time.monotonic()), "ticks": _percentiles(ticks, 1e6), "long_ticks": long_ticks,
            "overruns": snapshot.overruns - overruns_before,
            "latencies": latencies, "rtf": snapshot.real_time_factor,
            "policy_steps": control.stage.steps - steps_before}


def bench_loop(seconds: float, config_path: str | None) -> int:
    """The daemon's tick beside the core it cannot do without (measured first, in this run), and its command
    latency beside raw Zenoh's (the same puts, at the same time): the daemon recording, fed a 1 kHz stream
    from another process, policy idle then busy."""
    import tempfile

    from service.daemon import Daemon
    from service.teleop.mode import TeleopMode

    config = load_config(config_path) if config_path else DaemonConfig()
    rate = config.control.physics_rate_hz
    period_ms = 1e3 / rate
    config.control.tick_stats_window = max(config.control.tick_stats_window, int(2.5 * rate))  # 2 s between reads
    print(f"npst bench loop: {seconds:.0f} s per phase at {rate} Hz; commands at {LOOP_COMMAND_RATE_HZ:.0f} Hz over "
          f"Zenoh from another process; isolation '{config.control.isolation}'; {_placement(config)}; load average "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    core = _percentiles(core_baseline(config, seconds).tolist(), 1e6)
    # not the target's baseline: the same core under the loop's clock shows what pacing alone costs
    paced_core = _percentiles(core_baseline(config, seconds, paced=True).tolist(), 1e6)
    with tempfile.TemporaryDirectory() as folder:
        config.zenoh.listen = [free_local_endpoint()]
        config.recording.directory = folder
        daemon = Daemon(config)
        mode = daemon.mode
        if not isinstance(mode, TeleopMode):
            print(f"npst bench loop: robot model {config.robot.model!r} is not the teleoperated Panda")
            return 2
        daemon.start()
        control = mode.control
        stream = CommandStream(config.zenoh.listen[0], f"{config.zenoh.key_prefix}/{config.robot.name}/cmd",
                               LOOP_COMMAND_RATE_HZ, 2 * seconds + 30.0)
        arrivals: list[tuple[float, float, int]] = []
        try:
            stream.start()
            time.sleep(1.0)
            phases = {"policy idle (style none)": _measure_phase(control, seconds, 1.0 / rate)}
            styles = [s for s in mode.stage.state.available if s != "none"]
            if styles:
                mode.stage.request(styles[0], 1.0)
                time.sleep(0.5)
                phases[f"policy busy (style {styles[0]})"] = _measure_phase(control, seconds, 1.0 / rate)
        finally:
            arrivals = stream.stop()
            daemon.stop()
        recorded = daemon.recorder is not None
    print(_format("core: Ruckig + IK + mj_step, unpaced", core, "us"))
    print(_format("core, paced by the loop's clock (a diagnostic)", paced_core, "us"))
    for name, phase in phases.items():
        ticks = phase["ticks"]
        begin, end = phase["window"]
        raw_of = {seq: latency for at, latency, seq in arrivals if begin <= at < end}
        # The loop uses the newest command at each tick: compare it with raw Zenoh over those same commands.
        used = [(latency, raw_of[seq]) for seq, latency in phase["latencies"].items() if seq in raw_of]
        phase["latency"] = _percentiles([d for d, _ in used]) if used else None
        phase["raw"] = _percentiles([r for _, r in used]) if used else None
        print(f"  {name}: real-time factor {phase['rtf']:.3f}, policy steps {phase['policy_steps']}, overruns "
              f"{phase['overruns']} of {ticks['n']} ticks ({100 * phase['overruns'] / ticks['n']:.2f} %; "
              f"{phase['long_ticks']} ticks took longer than a period to compute)")
        print(_format("  tick compute", ticks, "us"))
        if raw_of:
            print(_format("  raw Zenoh, every command", _percentiles(list(raw_of.values())), "ms"))
        if used:
            print(f"    the loop used {len(used)} of the {len(raw_of)} commands (the newest at each tick):")
            print(_format("  raw Zenoh, those commands", phase["raw"], "ms"))
            print(_format("  stamp -> tick, those commands", phase["latency"], "ms"))
            print(_format("  added, command by command", _percentiles([d - r for d, r in used]), "ms"))
    if not styles:
        print("  no style weights loaded from", config.policy.weights_dir, "- the targets are checked with the policy idle")
    if not recorded:
        print("  note: the recording stopped during the run (see the daemon's error events)")
    name, phase = list(phases.items())[-1]
    ticks, latency, raw = phase["ticks"], phase["latency"], phase["raw"]
    share = phase["overruns"] / ticks["n"]
    checks = [(f"tick p99 <= {TICK_P99_TARGET:g}x the core's p99", ticks["p99"] <= TICK_P99_TARGET * core["p99"],
               f"{ticks['p99']:.0f} us vs {core['p99']:.0f} us: {ticks['p99'] / core['p99']:.2f}x"),
              (f"overruns <= {100 * OVERRUN_TARGET:g} % of ticks", share <= OVERRUN_TARGET, f"{100 * share:.3f} %")]
    if latency is not None and raw is not None:
        added = latency["p99"] - raw["p99"]
        checks.append(("latency added over raw Zenoh at p99 <= one control period", added <= period_ms,
                       f"p99 {latency['p99']:.3f} - {raw['p99']:.3f} ms over the same commands = {added:.3f} ms: "
                       f"{added / period_ms:.2f} periods"))
    else:
        checks.append(("latency added over raw Zenoh", False, "no command reached the loop or the raw receiver"))
    print(f"  targets, {name}:")
    for what, ok, value in checks:
        print(f"    {'met   ' if ok else 'MISSED'} {what}: {value}")
    print(f"  diagnostic: the paced core's p99 is {paced_core['p99'] / core['p99']:.2f}x the unpaced core's; the tick's "
          f"p99 is {ticks['p99'] / paced_core['p99']:.2f}x the paced core's")
    return 0


# --- recording ----------------------------------------------------------------------------
def _rss_mb() -> float:
    with open("/proc/self/statm") as handle:
        return int(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def bench_recording(sim_seconds: float, config_path: str | None) -> int:
    """Record ``sim_seconds`` of snapshots as fast as possible and watch memory and file sizes."""
    import dataclasses
    import tempfile
    from pathlib import Path

    from service.events import EventQueue
    from service.recording import Recorder
    from service.teleop.loop import build_panda_loop
    from service.teleop.recording import TeleopRecording, teleop_blueprint

    config = load_config(config_path) if config_path else DaemonConfig()
    loop = build_panda_loop(config, EventQueue())
    template = loop.latest_snapshot
    rate = config.recording.rate_hz
    frames = int(sim_seconds * rate)
    trajectory = shape_trajectory("figure8", ShapeSpec())
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "bench.rrd"
        schema = TeleopRecording(loop.robot.link_geometry(), config.robot.workspace, rate)
        recorder = Recorder(config.recording, path, None, teleop_blueprint(config.recording.trail_seconds),
                            schema.log_static)
        recorder.start()
        samples = []
        started = time.monotonic()
        for frame in range(frames):
            t = frame / rate
            target = trajectory(t).tolist()
            snapshot = dataclasses.replace(template, sim_time=t, wall_time=started + t, operator_target=target,
                                           ee_position=target, setpoint=target)
            schema.snapshot(recorder, snapshot, [0.001])
            if frame % max(1, frames // 10) == 0:
                samples.append((t, _rss_mb()))
        recorder.close()
        elapsed = time.monotonic() - started
        sizes = [p.stat().st_size / 2**20 for p in recorder.segments]
    print(f"npst bench recording: {sim_seconds / 60:.0f} min of {rate:.0f} Hz snapshots recorded in {elapsed:.0f} s "
          f"(rotation every {config.recording.rotate_after_s:.0f} s)")
    for t, rss in samples:
        print(f"  sim {t / 60:6.1f} min  RSS {rss:7.1f} MB")
    first = samples[min(1, len(samples) - 1)][1]
    print(f"  RSS growth from 10% to the end: {samples[-1][1] / first:.2f}x; "
          f"segments {len(sizes)}: {', '.join(f'{s:.1f} MB' for s in sizes)}")
    return 0


# --- flood --------------------------------------------------------------------------------
FLOOD_PUBLISHERS = 3
FLOOD_RATE_HZ = 4000.0  # all publishers together: the flood measured in issue 13
FLOOD_HELD = (0.5, 0.0, 0.45)  # the operator holds this target throughout
FLOOD_POLICIES = ("any", "exclusive")  # under any, the flood's valid targets are obeyed; under exclusive, not
RECOVERY_S = 1.0  # the arm must be back on the operator's target this long after the flood's last message
SETTLE_WINDOW_S = 3.0  # how long after the flood the state log is kept to see when the arm settled
SETTLED_MM = 5.0


def _flooder(endpoint: str, key: str, rate_hz: float, seconds: float, seed: int, ready, go, total, last_put) -> None:
    """A child process putting on ``key`` at ``rate_hz``: random targets and random bytes, alternately.
    ``last_put`` ends up holding the monotonic time (one clock for all processes) of the flood's last put."""
    rng = np.random.default_rng(seed)
    with zenoh.open(client_config([endpoint])) as session:
        publisher = session.declare_publisher(key)
        ready.release()
        go.wait()

        def put(index: int) -> None:
            if index % 2:
                publisher.put(rng.bytes(int(rng.integers(1, 4000))))
            else:
                publisher.put(msgpack.packb({"pos": rng.uniform(-1.0, 2.0, 3).tolist(),
                                             "vel": rng.uniform(-9, 9, 3).tolist(), "seq": int(rng.integers(0, 2**31))}))

        sent = _put_at_rate(rate_hz, seconds, put)
        finished = time.monotonic()
        publisher.undeclare()
    with total.get_lock():
        total.value += sent
    with last_put.get_lock():
        last_put.value = max(last_put.value, finished)


class _StateLog:
    """Every state message with its arrival time, from a session of its own (the callback only appends)."""

    def __init__(self, endpoint: str, key: str) -> None:
        self.samples: list[tuple[float, bytes]] = []  # (arrival, msgpack payload), decoded in between()
        self._session = zenoh.open(client_config([endpoint]))
        self._subscriber = self._session.declare_subscriber(
            key, lambda sample: self.samples.append((time.monotonic(), sample.payload.to_bytes())))

    def between(self, start: float, end: float) -> list[tuple[float, dict]]:
        return [(t, msgpack.unpackb(p, raw=False)) for t, p in list(self.samples) if start <= t < end]

    def close(self) -> None:
        self._subscriber.undeclare()
        self._session.close()


def _phase_figures(states: list[tuple[float, dict]], start: float, end: float) -> dict:
    if len(states) < 2:
        return {"state_hz": len(states) / (end - start), "max_gap_s": end - start, "rtf": 0.0, "p99_us": float("nan"),
                "overruns": 0}
    times = [t for t, _ in states]
    first, last = states[0][1], states[-1][1]
    return {"state_hz": len(states) / (end - start),
            "max_gap_s": max(np.diff([start, *times, end])),
            "rtf": (last["sim_time"] - first["sim_time"]) / (times[-1] - times[0]),
            "p99_us": last["tick_us"].get("p99", float("nan")) if last.get("tick_us") else float("nan"),
            "overruns": last["overruns"] - first["overruns"]}


def _mm_from_held(state: dict, field: str) -> float:
    return 1000.0 * float(np.linalg.norm(np.subtract(state[field], FLOOD_HELD)))


def _recovery_figures(states: list[tuple[float, dict]], flood_end: float) -> dict:
    """Where the arm (and the smoother's set-point) was ``RECOVERY_S`` after the flood's last message, by
    the first state that arrived then, and when it settled for good within ``SETTLED_MM`` of the target."""
    at = next((s for t, s in states if t >= flood_end + RECOVERY_S), None)
    settled: float | None = 0.0  # stays 0 when the arm never left the target
    for t, s in reversed(states):
        if _mm_from_held(s, "ee_position") > SETTLED_MM:
            settled = None if s is states[-1][1] else next(u for u, _ in states if u > t) - flood_end
            break
    return {"arm_mm": _mm_from_held(at, "ee_position") if at else float("nan"),
            "setpoint_mm": _mm_from_held(at, "setpoint") if at else float("nan"),
            "settled_s": settled, "counters": at or (states[-1][1] if states else {})}


def _hold_target(client, stop: threading.Event, rate_hz: float = 100.0) -> None:
    while not stop.wait(1.0 / rate_hz):
        client.send(FLOOD_HELD)


def _flood_run(seconds: float, config_path: str | None, policy: str) -> dict:
    """A quiet phase, then the flood, then the recovery, against one daemon with ``operator_policy``."""
    import multiprocessing
    import tempfile
    from pathlib import Path

    context = multiprocessing.get_context("spawn")
    with tempfile.TemporaryDirectory() as folder, \
            DaemonProcess("--set", f"control.operator_policy={policy}", config=config_path,
                          record=Path(folder) / "flood.rrd") as daemon, daemon.client() as client:
        key = f"npst/{daemon.robot}"
        log = _StateLog(daemon.endpoint, f"{key}/state")
        client.become_operator("bench")
        client.watch()
        stop = threading.Event()
        operator = threading.Thread(target=_hold_target, args=(client, stop), daemon=True)
        operator.start()
        try:
            time.sleep(2.0)  # reach the held target, fill the tick statistics window
            quiet_start = time.monotonic()
            time.sleep(seconds)
            quiet_end = time.monotonic()
            ready, go = context.Semaphore(0), context.Event()
            total, last_put = context.Value("l", 0), context.Value("d", 0.0)
            flooders = [context.Process(target=_flooder, args=(daemon.endpoint, f"{key}/cmd", FLOOD_RATE_HZ /
                                                              FLOOD_PUBLISHERS, seconds, i, ready, go, total, last_put))
                        for i in range(FLOOD_PUBLISHERS)]
            for process in flooders:
                process.start()
            for _ in flooders:  # started and connected: their start-up is not part of either phase
                ready.acquire(timeout=60.0)
            flood_start = time.monotonic()
            go.set()
            for process in flooders:
                process.join(seconds + 30.0)
            # The flood ends with its last put, not when the flooders' processes have exited (some 0.3 s later).
            flood_end = last_put.value or time.monotonic()
            time.sleep(max(0.0, flood_end + SETTLE_WINDOW_S - time.monotonic()))
        finally:
            stop.set()
            operator.join()
            log.close()
        reasons: dict[str, int] = {}
        for event in client.events():
            if event["kind"] == "rejected":
                reason = event["data"]["reason"]
                reasons[reason] = reasons.get(reason, 0) + event["data"].get("count", 1)
        return {"policy": policy, "sent": total.value, "flood_s": flood_end - flood_start, "reasons": reasons,
                "quiet": _phase_figures(log.between(quiet_start, quiet_end), quiet_start, quiet_end),
                "flood": _phase_figures(log.between(flood_start, flood_end), flood_start, flood_end),
                **_recovery_figures(log.between(flood_end, flood_end + SETTLE_WINDOW_S), flood_end)}


def _print_flood_run(run: dict) -> None:
    quiet, flood, counters = run["quiet"], run["flood"], run["counters"]
    print(f"operator_policy {run['policy']} ({run['sent']} sent in {run['flood_s']:.1f} s)")
    for name, f in (("quiet", quiet), ("flood", flood)):
        print(f"  {name:<6} state {f['state_hz']:6.1f} Hz (longest gap {f['max_gap_s'] * 1000:6.0f} ms), real-time "
              f"factor {f['rtf']:.3f}, tick p99 {f['p99_us']:7.0f} us, overruns {f['overruns']}")
    print(f"  daemon counters {RECOVERY_S:g} s after: accepted {counters.get('accepted')}, rejected "
          f"{counters.get('rejected')} ({', '.join(f'{r} {n}' for r, n in sorted(run['reasons'].items())) or 'none'})")
    settled = run["settled_s"]
    print(f"  {RECOVERY_S:g} s after the last flood message: set-point {run['setpoint_mm']:.1f} mm, arm "
          f"{run['arm_mm']:.1f} mm from the operator's target; the arm settled within {SETTLED_MM:g} mm "
          + ("throughout" if settled == 0.0 else f"{settled:.2f} s after" if settled is not None
             else f"not within {SETTLE_WINDOW_S:g} s"))
    checks = [("state rate >= 90% of quiet", flood["state_hz"] >= 0.9 * quiet["state_hz"],
               f"{flood['state_hz'] / quiet['state_hz'] * 100:.0f} %"),
              ("real-time factor >= 0.95", flood["rtf"] >= 0.95, f"{flood['rtf']:.3f}"),
              ("tick p99 <= 2x quiet", flood["p99_us"] <= 2 * quiet["p99_us"], f"{flood['p99_us'] / quiet['p99_us']:.2f}x"),
              (f"arm within {SETTLED_MM:g} mm of the operator {RECOVERY_S:g} s after", run["arm_mm"] <= SETTLED_MM,
               f"{run['arm_mm']:.1f} mm")]
    for name, ok, value in checks:
        print(f"  {'met   ' if ok else 'MISSED'} {name}: {value}")


def bench_flood(seconds: float, config_path: str | None) -> int:
    """The flood against each operator policy, each with its own daemon and quiet phase."""
    print(f"npst bench flood: {FLOOD_PUBLISHERS} publishers, {FLOOD_RATE_HZ:.0f} messages/s together (half random "
          f"targets, half random bytes, no operator id) for {seconds:g} s, against {seconds:g} s quiet in the same "
          f"daemon; the operator holds {list(FLOOD_HELD)} at 100 Hz. Flood messages that neither counter shows were "
          f"dropped by Zenoh before the inbox (downsampling, congestion)")
    for policy in FLOOD_POLICIES:
        _print_flood_run(_flood_run(seconds, config_path, policy))
    return 0


HOSTILE_PAYLOADS = (b"\xc1\x00\xff", msgpack.packb({"pos": [float("nan"), 0.0, 0.4]}), msgpack.packb({"seq": 1}),
                    msgpack.packb({"pos": [9.0, -9.0, 9.0], "vel": [50.0, 50.0, 50.0]}), b"[" * 10_000,
                    msgpack.packb({"pos": [0.5, 0.0, 0.4], "operator": "x" * 200}))


def _rss_of(pid: int) -> float:
    with open(f"/proc/{pid}/status") as handle:
        for line in handle:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def _folder_mb(folder) -> float:
    return sum(p.stat().st_size for p in folder.glob("*.rrd")) / 2**20


def _soak_operator(daemon, stop: threading.Event, reconnect_every_s: float, counts: dict) -> None:
    """Stream a figure-eight at 50 Hz, reconnecting (new session, new operator token) now and then."""
    trajectory = shape_trajectory("figure8", ShapeSpec(speed=0.15))
    start = time.monotonic()
    while not stop.is_set():
        with daemon.client() as client:
            client.become_operator()
            session_end = time.monotonic() + reconnect_every_s
            while time.monotonic() < session_end and not stop.wait(0.02):
                client.send(trajectory(time.monotonic() - start))
        counts["reconnections"] += 1


def _soak_hostile(daemon, stop: threading.Event, style_every_s: float, counts: dict) -> None:
    """Bad payloads at 50 Hz and a style switch every ``style_every_s`` (with a bad one among them)."""
    with daemon.client() as client:
        styles = client.style().get("available", ["none"])
        next_switch, k = time.monotonic(), 0
        while not stop.wait(0.02):
            client.put_raw("cmd", HOSTILE_PAYLOADS[k % len(HOSTILE_PAYLOADS)])
            k += 1
            if time.monotonic() >= next_switch:
                name = styles[counts["style_switches"] % len(styles)]
                reply = client.style(name, strength=0.5 + 0.5 * (counts["style_switches"] % 2), timeout=5.0)
                counts["style_switches"] += 1
                counts["style_errors"] += not reply.get("ok")
                client.style("no-such-style", timeout=5.0)
                next_switch = time.monotonic() + style_every_s
        counts["hostile"] = k


def bench_soak(minutes: float, config_path: str | None) -> int:
    """Everything at once for ``minutes``: commands, style switches, hostile payloads, reconnections."""
    import tempfile
    from pathlib import Path

    seconds = minutes * 60.0
    report_every = min(60.0, max(5.0, seconds / 3))
    counts = {"reconnections": 0, "style_switches": 0, "style_errors": 0, "hostile": 0}
    rows = []
    with tempfile.TemporaryDirectory() as folder, \
            DaemonProcess(config=config_path, record=Path(folder) / "soak.rrd") as daemon, daemon.client() as watcher:
        stop = threading.Event()
        workers = [threading.Thread(target=_soak_operator, args=(daemon, stop, 20.0, counts), daemon=True),
                   threading.Thread(target=_soak_hostile, args=(daemon, stop, 10.0, counts), daemon=True)]
        for worker in workers:
            worker.start()
        print(f"npst bench soak: {minutes:g} min; operator at 50 Hz reconnecting every 20 s, 50 hostile payloads/s, "
              f"a style switch every 10 s; a row every {report_every:.0f} s")
        print("   min   RSS MB  tick p50/p99 us  RTF    overruns  recording MB  accepted  rejected  status")
        process = daemon.process
        assert process is not None  # started on entering the with
        started = time.monotonic()
        previous = watcher.state(timeout=10.0)
        previous_at = time.monotonic()
        try:
            while time.monotonic() - started < seconds and process.poll() is None:
                time.sleep(min(report_every, max(0.0, seconds - (time.monotonic() - started))))
                state, now = watcher.state(fresh=True, timeout=10.0), time.monotonic()
                row = {"minute": (now - started) / 60.0, "rss": _rss_of(process.pid),
                       "p50": state["tick_us"].get("p50", 0.0), "p99": state["tick_us"].get("p99", 0.0),
                       "rtf": (state["sim_time"] - previous["sim_time"]) / (now - previous_at),
                       "overruns": state["overruns"] - previous["overruns"], "recording": _folder_mb(Path(folder)),
                       "accepted": state["accepted"], "rejected": state["rejected"], "status": state["status_name"]}
                rows.append(row)
                previous, previous_at = state, now
                print(f"  {row['minute']:5.1f}  {row['rss']:7.1f}  {row['p50']:6.0f} / {row['p99']:6.0f}   "
                      f"{row['rtf']:.3f}  {row['overruns']:8d}  {row['recording']:12.1f}  {row['accepted']:8d}  "
                      f"{row['rejected']:8d}  {row['status']}")
        finally:
            stop.set()
            for worker in workers:
                worker.join(30.0)
            alive = watcher.daemon_alive()
    problems = []
    if not rows:
        problems.append("no report at all")
    else:
        if any(r["status"] == "fault" for r in rows) or not alive:
            problems.append("the daemon faulted or lost its alive token")
        if len(rows) >= 2 and rows[-1]["rss"] > 1.2 * rows[0]["rss"]:
            problems.append(f"memory grew {rows[-1]['rss'] / rows[0]['rss']:.2f}x from the first report")
        if min(r["rtf"] for r in rows) < 0.95:
            problems.append(f"real-time factor fell to {min(r['rtf'] for r in rows):.3f}")
        if counts["style_errors"]:
            problems.append(f"{counts['style_errors']} valid style switches refused")
    print(f"  {counts['reconnections']} reconnections, {counts['style_switches']} style switches, "
          f"{counts['hostile']} hostile payloads")
    print("  verdict: " + ("PASS" if not problems else "FAIL: " + "; ".join(problems)))
    return 0


def run(args) -> int:
    try:
        if args.target == "soak":
            return bench_soak(args.minutes, args.config)
        if args.target == "flood":
            return bench_flood(args.seconds, args.config)
        if args.target == "latency":
            return bench_latency(args.seconds, args.config)
        if args.target == "recording":
            return bench_recording(args.seconds, args.config)
        return bench_loop(args.seconds, args.config)
    except ConfigError as error:
        print(f"npst bench: {error}")
        return 2
