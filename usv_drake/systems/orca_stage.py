"""ORCA as Drake systems: the controller's command is the preferred velocity.

One system per vessel (it computes its own ORCA velocity from every vessel's state) or
one for the whole fleet; both call :func:`usv_drake.model.orca.orca_velocities`, so they
agree exactly.
"""

from collections.abc import Callable

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import LeafSystem, ValueProducer

from usv_drake.model.orca import OrcaParams, Polygons, orca_velocities
from usv_drake.systems.plant import STATE_SIZE
from usv_drake.systems.ports import input_view

#: ``moving_at(t)``: moving obstacles at time ``t``, rows ``(x, y, radius)`` with the radius
#: grown by ``margin / 2``, shape ``(M, 3)``, and their velocities ``(M, 2)``.
MovingAt = Callable[[float], tuple[np.ndarray, np.ndarray]]


class OrcaStage(LeafSystem):
    """ORCA for the vessels ``only`` (one vessel, or all of them).

    Ports:
        nominal (input, 2K): the preferred velocities of the ``K`` vessels computed.
        fleet_state (input, 5N): every vessel's state.
        velocity_command (output, 2) for one vessel, velocity_commands (output, 2N) for all:
            the ORCA velocities, inside ``confine``'s box.
        events (output, K): 1 for a vessel whose neighbour lines could not all hold (ORCA
            took the velocity that violates them least), else 0.

    Args:
        size: The fleet's size ``N``.
        params: ORCA's parameters.
        polygons: The fixed obstacles as polygons (grown by ``margin / 2``).
        moving_at: The moving obstacles at a time.
        only: The vessel computed, or None for every vessel.
    """

    def __init__(
        self,
        size: int,
        params: OrcaParams,
        polygons: Polygons,
        moving_at: MovingAt,
        only: int | None = None,
    ):
        super().__init__()
        self._params = params
        self._polygons = polygons
        self._moving_at = moving_at
        self._only = None if only is None else np.array([only], dtype=np.intp)
        count = size if only is None else 1
        self._preferred = np.zeros((size, 2))
        self.nominal_port = self.DeclareVectorInputPort("nominal", 2 * count)
        self.fleet_state_port = self.DeclareVectorInputPort("fleet_state", STATE_SIZE * size)
        self._result = self.DeclareCacheEntry(
            "orca",
            ValueProducer(allocate=Value[object], calc=self._calc_result),
            {self.nominal_port.ticket(), self.fleet_state_port.ticket(), self.time_ticket()},
        )
        name = "velocity_command" if only is not None else "velocity_commands"
        self.command_port = self.DeclareVectorOutputPort(
            name, 2 * count, self._calc_command, {self._result.ticket()}
        )
        self.events_port = self.DeclareVectorOutputPort(
            "events", count, self._calc_events, {self._result.ticket()}
        )

    def _calc_result(self, context, value) -> None:
        states = np.asarray(input_view(self.fleet_state_port, context)).reshape(-1, STATE_SIZE)
        nominal = np.asarray(input_view(self.nominal_port, context)).reshape(-1, 2)
        preferred = self._preferred  # only the rows computed are read
        if self._only is None:
            preferred = nominal
        else:
            preferred[self._only] = nominal
        moving, moving_velocities = self._moving_at(context.get_time())
        finite = np.isfinite(preferred).all(axis=1)
        velocities, held = orca_velocities(
            states[:, :2],
            states[:, 3:5],
            preferred if finite.all() else np.where(finite[:, None], preferred, 0.0),
            self._params,
            self._polygons,
            moving,
            moving_velocities,
            only=self._only,
        )
        asked = preferred if self._only is None else preferred[self._only]
        broken = ~np.isfinite(asked).all(axis=1)
        if broken.any():
            # A non-finite command is passed on to the plant, for the run's monitor to
            # report as the divergence it is.
            velocities = np.where(broken[:, None], asked, velocities.reshape(-1, 2))
        value.set_value((velocities.reshape(-1), np.asarray(held, bool).reshape(-1)))

    def _calc_command(self, context, output) -> None:
        output.set_value(self._result.Eval(context)[0])

    def _calc_events(self, context, output) -> None:
        output.set_value(np.where(self._result.Eval(context)[1], 0.0, 1.0))
