"""The experiment's configuration: one TOML file with five sections.

    [evolution]      -> hmhe.EvolutionConfig   (pool size, rated per generation, operators, SOM...)
    [world]          -> sim.WorldConfig        (physics and control rates, arena, agent constants)
    [protocol]       -> ProtocolConfig         (generations, trial time limit, telemetry)
    [questionnaire]  -> QuestionnaireConfig    (instrument, schedule, item order)
    [display]        -> console.display.DisplayConfig (top-down / first-person / split view)

`config/example.toml` documents every key. Every key is optional; a missing key takes its default.
Unknown keys and bad values are refused before anything starts, with the dotted key named
(`protocol.trial_seconds`), as a `ConfigError` (a `ConsoleError`: exit status 2). Every problem
of a config is reported at once, one line each, so a file is fixed in one pass. Numbers beyond
`MAX_MAGNITUDE` are refused whatever the key (`world.arena_length = 1e308` is finite but no
experiment, and the physics would not survive it). `--set` and a sweep grid override any key
the file may hold, nested ones too (`world.agents.neck.lam`), validated the same way.

The plain-IEC condition uses a pool of `evolution.n_rated` (7 by default) whatever
`evolution.pool_size` says, so that both conditions ask the same number of ratings per generation
(paper §3); see `ExperimentConfig.evolution_for`.
"""

from __future__ import annotations

from console.config.experiment import CONDITIONS, SECTIONS, ExperimentConfig, check_condition
from console.config.loading import load_config
from console.config.sections import DEFAULT_MIN_TRIAL_S, ProtocolConfig, QuestionnaireConfig
from console.config.values import MAX_MAGNITUDE, ConfigError

__all__ = [
    "CONDITIONS",
    "DEFAULT_MIN_TRIAL_S",
    "MAX_MAGNITUDE",
    "SECTIONS",
    "ConfigError",
    "ExperimentConfig",
    "ProtocolConfig",
    "QuestionnaireConfig",
    "check_condition",
    "load_config",
]
