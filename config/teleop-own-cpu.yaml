# Teleoperation with the 1 kHz loop on a CPU of its own, busy-waiting to each tick (`npst daemon --config
# config/teleop-own-cpu.yaml`). The daemon, Zenoh and the policy worker run on every other CPU. Pick a CPU
# nothing else needs (on Linux, one kept from other programs with isolcpus or a cpuset); the daemon refuses
# to start, exit 2, if this process may not run on it or none is left for the rest.
# `npst bench loop --config config/teleop-own-cpu.yaml` measures it (README, Benchmarks).
control:
  cpus: [1]
  wait: spin
