"""The handles :func:`usv_drake.wiring.fleet.add_fleet` returns: a fleet's systems and ports."""

from dataclasses import dataclass, field

from pydrake.systems.framework import Diagram, OutputPort, System
from pydrake.systems.primitives import VectorLogSink

from usv_drake.scenario.schema import Scenario


@dataclass
class Fleet:
    """A fleet added to a diagram builder: handles to its systems, ports and loggers.

    System names are stable and speak the user's language: ``usv_3`` (plant), ``leader_6``
    or ``follower_3`` (controller), ``sensor_3``, ``link_1_to_3`` (vessel 1's state on its
    way to vessel 3), ``fleet_state`` (every plant's state side by side), ``fleet_log``; a
    vessel model adds its own (``autopilot_3``, ``environment``). The vectorised fleet has
    ``usv_fleet``, ``fleet_sensors``, ``fleet_links`` and ``followers`` instead.

    Attributes:
        scenario: The scenario it was built from.
        mode: ``per_vessel`` or ``vectorized``: how it was built.
        systems: Every system it added, by name, loggers included.
        plants: Per vessel: one plant per vessel, in fleet order; vectorised: the one plant.
        controllers: Per vessel: one controller per vessel, in fleet order (the leader's
            made by the pair's ``leader``); vectorised: the leader's, then the followers'.
        sensors: Per vessel: one obstacle sensor per vessel; vectorised: the leader's, then
            the followers'.
        links: The system that carries vessel ``j``'s state to vessel ``i``, keyed by
            ``(j, i)`` (vectorised: one system carries them all).
        fleet_state_port: Every vessel's state ``[x, y, θ, vx, vy]`` side by side (``5N``).
        fleet_log: Logger of ``fleet_state_port`` at every control step.
        draws_log: Logger of the leader's count of escape draws.
        escape_state_log: When the escape keeps state (``tangent``), logger of every
            vessel's escape state side by side (``None`` otherwise).
        visualizer: The Meshcat visualiser, when the fleet was added with one.
        event_logs: Per stage between controllers and plants that reports events (the
            ``cbf`` filter's infeasible QPs), the logger of its per-vessel events, by the
            stage's name.
        guidance_log: With guidance, logger of the leader's ``guidance`` output (plans
            made, active segment, cross-track error) at every step (``None`` otherwise).
        diagram: The diagram, when :func:`usv_drake.wiring.fleet.build_fleet` built it
            (``None`` after ``add_fleet`` alone: the caller builds it).
        fingerprint: The content of the scenario when the fleet was built from it
            (``usv_drake.scenario.snapshot.fingerprint``): ``simulate`` refuses to sail the
            fleet for a scenario of other content, or for this one changed since.
    """

    scenario: Scenario
    mode: str
    systems: dict[str, System]
    plants: list[System]
    controllers: list[System]
    sensors: list[System]
    links: dict[tuple[int, int], System]
    fleet_state_port: OutputPort
    fleet_log: VectorLogSink
    draws_log: VectorLogSink
    escape_state_log: VectorLogSink | None = None
    visualizer: System | None = None
    event_logs: dict[str, VectorLogSink] = field(default_factory=dict)
    guidance_log: VectorLogSink | None = None
    diagram: Diagram | None = field(default=None)
    fingerprint: bytes | None = None

    @property
    def leader(self) -> int:
        """Index of the leader."""
        return self.scenario.leader_index

    @property
    def state_system(self) -> System:
        """The system whose output :attr:`fleet_state_port` is."""
        return self.fleet_state_port.get_system()
