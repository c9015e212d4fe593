"""A running session seen and steered from outside: status file, control channel, session rows.

A running console publishes `status.json` in its session folder (`status`), listens on an
owner-only Unix socket there (`channel`: `control.sock`), and a front end serves both through one
`link`. `session_rows` is what the monitor lists. The monitor's screens are in
`console.tui.monitor`; everything here imports without Textual.
"""
