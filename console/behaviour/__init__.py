"""Background behaviour runs of the pool, for HMHE in behaviour space.

- `runs`: one request run to its features (`run_request`): the partner model fitted to the
  session's telemetry, every gene run headless in its own world, features averaged over runs.
- `runner`: where a request runs: `InlineRunner` (this process: headless sessions, tests) or
  `ProcessRunner` (a separate low-priority process with its own pybullet client, so the live
  world does not slow down). Both give the same features: the runs are seeded.
- `keeper`: `BehaviourKeeper.poll(protocol)` starts the protocol's request and hands the result
  back (`submit_behaviour`); the Textual console polls it every frame, the headless runner when
  the protocol waits.
"""
