"""One trial as it is recorded: its ticks, telemetry, world events and, at its end, the record
the journal keeps of it (the `trial_record` of its rating)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from console.protocol.steps import TrialStep
from sim.types import Snapshot

if TYPE_CHECKING:
    from console.store.telemetry import TelemetryWriter


@dataclass
class TrialRecording:
    """The trial in progress (phase "trial")."""

    step: TrialStep
    started_clock: float
    started_at: str
    paused_s: float = 0.0
    snapshots: list[Snapshot] = field(default_factory=list)
    last_t: float = 0.0
    prev_contact: bool = False
    prev_sound: bool = False
    prev_charge: bool = False
    world_events: list[list[Any]] = field(default_factory=list)
    telemetry: TelemetryWriter | None = None

    def tick(self, snapshot: Snapshot) -> None:
        """Keep one control tick: its snapshot, its telemetry row, its world-event onsets."""
        self.snapshots.append(snapshot)
        self.last_t = float(snapshot.t)
        if self.telemetry is not None:
            self.telemetry.append(snapshot)
        self._note_world_events(snapshot)

    def _note_world_events(self, snap: Snapshot) -> None:
        ev = snap.events
        contact, sound, charge = bool(ev.contact), bool(ev.sound), bool(ev.charge)
        # Onsets only: a held button or a lasting contact is one event.
        if contact and not self.prev_contact:
            self.world_events.append([float(snap.t), "contact", float(ev.contact_force)])
        if sound and not self.prev_sound:
            self.world_events.append([float(snap.t), "sound", None])
        if charge and not self.prev_charge:
            self.world_events.append([float(snap.t), "charge", float(ev.charged)])
        self.prev_contact, self.prev_sound, self.prev_charge = contact, sound, charge

    def features(self) -> dict[str, float]:
        """The trial's behaviour features (sim.features)."""
        from sim.features import behaviour_features

        # "Stopped" is the world's own flat-battery threshold, whatever the config sets it to.
        flat = float(self.step.world_config.battery_low)
        return {
            k: float(v) for k, v in behaviour_features(self.snapshots, battery_flat=flat).items()
        }

    def record(
        self, ended_by: str, ended_at: str, now: float, features: dict[str, float]
    ) -> dict[str, Any]:
        """The journal's record of the ended trial (the rating keeps it as `trial_record`)."""
        step = self.step
        return {
            "generation": step.generation,
            "trial": step.trial,
            "individual": step.individual,
            "world_seed": step.world_seed,
            "started_at": self.started_at,
            "ended_at": ended_at,
            "duration_s": self.last_t,
            "ticks": len(self.snapshots),
            "wall_duration_s": max(0.0, now - self.started_clock - self.paused_s),
            "paused_s": self.paused_s,
            "ended_by": ended_by,
            "restarts": step.restarts,
            "features": features,
            "world_events": self.world_events,
        }
