"""The sea as one system: its component table and the wave elevation at every vessel."""

from pydrake.systems.framework import BasicVector, LeafSystem

from usv_drake.model.wave_components import WaveComponents, wave_elevation
from usv_drake.systems.plant import STATE_SIZE


class Sea(LeafSystem):
    """A seeded sea state (:mod:`usv_drake.model.wave_components`) as ports.

    The component table is fixed when the system is made; the plants read it to compute
    their own wave loads at their own poses, and the visualiser to draw the surface.

    Ports:
        fleet_state (input, 5N): every vessel's ``[x, y, θ, vx, vy]``.
        wave_components (output, 6K): the table, as
            :meth:`~usv_drake.model.wave_components.WaveComponents.as_vector` lays it out.
        wave_elevation (output, N): the elevation η (m, up) at each vessel's position.

    Args:
        components: The sea's components.
        size: Number of vessels N.
    """

    def __init__(self, components: WaveComponents, size: int):
        super().__init__()
        self._components = components
        self._table = components.as_vector()
        self.fleet_state_port = self.DeclareVectorInputPort("fleet_state", STATE_SIZE * size)
        self.wave_components_port = self.DeclareVectorOutputPort(
            "wave_components",
            BasicVector(self._table.size),
            lambda context, output: output.set_value(self._table),
            prerequisites_of_calc={self.nothing_ticket()},
        )
        self.wave_elevation_port = self.DeclareVectorOutputPort(
            "wave_elevation", size, self._calc_elevation
        )

    @property
    def components(self) -> WaveComponents:
        """The sea's components."""
        return self._components

    def _calc_elevation(self, context, output) -> None:
        states = self.fleet_state_port.Eval(context).reshape(-1, STATE_SIZE)
        output.set_value(
            wave_elevation(self._components, states[:, 0], states[:, 1], context.get_time())
        )
