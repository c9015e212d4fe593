"""Running sessions without a terminal: the one trial loop and the simulated-participant policy.

The headless runner (`simulate`, `sweep`), the demo and the Textual console all drive the
protocol through this layer, so a trial is stepped and a simulated participant answers in one
way everywhere. `pacing` holds the fixed-step world clock, `signals` the stop request that turns
SIGINT/SIGTERM/SIGHUP into an interrupt. No Textual.
"""
