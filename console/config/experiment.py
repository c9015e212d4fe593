"""The whole config (`ExperimentConfig`: five sections) and the conditions it runs."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

from console.config.behaviour import BehaviourConfig
from console.config.building import build_section, core_config, section_problems
from console.config.sections import ProtocolConfig, QuestionnaireConfig
from console.config.values import ConfigError
from console.errors import ConsoleError

CONDITIONS: tuple[str, ...] = ("hmhe", "iec")
SECTIONS: tuple[str, ...] = (
    "evolution",
    "world",
    "protocol",
    "questionnaire",
    "display",
    "behaviour",
)


@dataclass(frozen=True)
class ExperimentConfig:
    """Everything that defines how a session runs; stored whole in every session.json."""

    evolution: Any = None  # hmhe.EvolutionConfig
    world: Any = None  # sim.WorldConfig
    protocol: ProtocolConfig = field(default_factory=ProtocolConfig)
    questionnaire: QuestionnaireConfig = field(default_factory=QuestionnaireConfig)
    display: Any = None  # console.display.DisplayConfig
    behaviour: BehaviourConfig = field(default_factory=BehaviourConfig)

    def __post_init__(self) -> None:
        if self.display is None:
            object.__setattr__(self, "display", core_config("display", {}))
        if self.evolution is None:
            object.__setattr__(self, "evolution", core_config("evolution", {}))
        if self.world is None:
            object.__setattr__(self, "world", core_config("world", {}))

    @classmethod
    def from_dict(
        cls, data: Mapping[str, Any], *, check_instrument: bool = True
    ) -> ExperimentConfig:
        """Build from a nested dict (a parsed TOML file); refuses unknown sections and keys."""
        if not isinstance(data, Mapping):
            raise ConfigError("config: must be a table of sections")
        problems = [
            f"{name}: unknown section (known: {', '.join(SECTIONS)})"
            for name in data
            if name not in SECTIONS
        ]
        problems += [
            f"{name}: must be a table"
            for name in SECTIONS
            if name in data and not isinstance(data[name], Mapping)
        ]
        sections = {
            name: data.get(name, {}) for name in SECTIONS if isinstance(data.get(name, {}), Mapping)
        }
        for name, values in sections.items():
            problems += section_problems(name, values)
        if problems:
            raise ConfigError("\n".join(problems))
        config = cls(**{name: build_section(name, values) for name, values in sections.items()})
        if check_instrument:
            config.load_instrument()
        return config

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """The nested dict that `from_dict` reads back to an equal config (JSON and TOML-able)."""
        return {
            "evolution": dict(self.evolution.to_dict()),
            "world": dict(self.world.to_dict()),
            "protocol": asdict(self.protocol),
            "questionnaire": asdict(self.questionnaire),
            "display": self.display.to_dict(),
            "behaviour": asdict(self.behaviour),
        }

    def with_overrides(self, overrides: Mapping[str, Any]) -> ExperimentConfig:
        """A copy with dotted keys replaced: `{"evolution.pool_size": 14}`, nested keys too
        (`{"world.agents.neck.lam": 2.0}`); validated whole, as a TOML file would be."""
        data = self.to_dict()
        problems = []
        for dotted, value in overrides.items():
            section, *keys = str(dotted).split(".")
            if section not in SECTIONS or not keys or not all(keys):
                problems.append(f"{dotted}: overrides are dotted keys such as protocol.generations")
                continue
            node = data[section]
            for depth, key in enumerate(keys[:-1]):
                child = node.setdefault(key, {})
                if not isinstance(child, dict):
                    where = ".".join([section, *keys[: depth + 1]])
                    problems.append(f"{dotted}: {where} is a value, not a table")
                    break
                node = child
            else:
                node[keys[-1]] = value
        try:
            config = ExperimentConfig.from_dict(data)
        except ConfigError as exc:
            problems += exc.problems
        if problems:
            raise ConfigError("\n".join(problems))
        return config

    def evolution_for(self, condition: str) -> Any:
        """The evolution config a condition runs: plain IEC rates its whole pool of n_rated."""
        return self.evolution.for_condition(check_condition(condition))

    def load_instrument(self) -> Any:
        """The questionnaire instrument, or a ConfigError naming questionnaire.instrument."""
        # Here, not at the top: questionnaires (numpy) costs about 0.2 s to import.
        import questionnaires

        try:
            instrument = questionnaires.load(self.questionnaire.instrument)
        except (OSError, ValueError, KeyError, LookupError) as exc:
            raise ConfigError(f"questionnaire.instrument: {exc}") from None
        if self.questionnaire.shuffle_items and not instrument.randomize:
            raise ConfigError(
                f"questionnaire.shuffle_items: instrument {instrument.id!r} forbids a shuffled "
                "item order"
            )
        return instrument


def check_condition(condition: str) -> str:
    """`condition` if it is one of CONDITIONS, else a ConsoleError naming the choices."""
    if condition not in CONDITIONS:
        raise ConsoleError(f"unknown condition {condition!r} (one of: {', '.join(CONDITIONS)})")
    return condition
