"""Draws the sea's surface around the fleet in Meshcat: a height field of tiles, coloured by height.

A sink beside :class:`~usv_drake.systems.visualizer.FleetVisualizer`: it reads the fleet's
state and changes nothing in the simulation. A square of ``cells × cells`` tiles follows
the fleet's centre (snapped to whole cells); each cell has one flat tile per colour band
(troughs dark blue to crests pale), and every ``every`` steps the tile of the band the
elevation at the cell's centre falls in is made visible and the others hidden. Positions
and visibility are what Meshcat records at a time, so ``replay.html`` plays the surface
too. It is drawn under the visualiser's root, so the top-down view turns it with the
fleet, just below the hulls and discs.
"""

import numpy as np
from pydrake.geometry import Box, Meshcat, Rgba
from pydrake.math import RigidTransform
from pydrake.systems.framework import EventStatus, LeafSystem

from usv_drake.model.wave_components import WaveComponents, wave_elevation
from usv_drake.systems.plant import STATE_SIZE
from usv_drake.systems.visualizer import ROOT

#: Colour bands from trough to crest (RGB, 0–1).
BAND_COLORS = (
    (0.10, 0.25, 0.55),
    (0.25, 0.50, 0.80),
    (0.55, 0.75, 0.92),
    (0.88, 0.95, 1.00),
)
#: Where the tiles lie (m): below the visualiser's discs (0) and trails.
SURFACE_Z = -0.02


class SeaSurface(LeafSystem):
    """The sea's elevation around the fleet, drawn every ``every`` control steps.

    Ports:
        fleet_state (input, 5N): every vessel's ``[x, y, θ, vx, vy]`` (where to centre).

    Args:
        meshcat: Where to draw (the visualiser's Meshcat).
        components: The sea's components.
        size: Number of vessels N.
        time_step: The control period (s).
        significant_height: Hs (m): the bands span ±Hs/2.
        cell: A tile's side (m).
        cells: Tiles along each side of the square.
        every: Draw every this many control steps.
    """

    def __init__(
        self,
        meshcat: Meshcat,
        components: WaveComponents,
        size: int,
        time_step: float,
        significant_height: float,
        cell: float = 2.0,
        cells: int = 20,
        every: int = 10,
    ):
        super().__init__()
        self._meshcat = meshcat
        self._components = components
        self._time_step = time_step
        self._half_range = 0.5 * significant_height
        self._cell = cell
        offsets = (np.arange(cells) - 0.5 * (cells - 1)) * cell
        grid_x, grid_y = np.meshgrid(offsets, offsets, indexing="ij")
        self._dx, self._dy = grid_x.ravel(), grid_y.ravel()
        self._shown = np.full(self._dx.size, -1)
        for band, color in enumerate(BAND_COLORS):
            for k in range(self._dx.size):
                path = self._path(k, band)
                meshcat.SetObject(path, Box(cell, cell, 0.002), Rgba(*color, 0.45))
                meshcat.SetTransform(path, RigidTransform([self._dx[k], self._dy[k], 0.0]))
                meshcat.SetProperty(path, "visible", False)
        self.fleet_state_port = self.DeclareVectorInputPort("fleet_state", STATE_SIZE * size)
        self.DeclarePeriodicPublishEvent(every * time_step, 0.0, self._publish)
        self.DeclareForcedPublishEvent(self._publish)

    @staticmethod
    def _path(cell: int, band: int) -> str:
        return f"{ROOT}/sea/{cell}/{band}"

    def centre(self, states: np.ndarray) -> np.ndarray:
        """Where the square is centred: the fleet's mean position, snapped to whole cells."""
        mean = np.mean(states[:, :2], axis=0)
        return np.round(mean / self._cell) * self._cell

    def bands(self, centre: np.ndarray, time: float) -> np.ndarray:
        """The colour band of every tile at ``time`` (0: deepest trough)."""
        x, y = centre[0] + self._dx, centre[1] + self._dy
        elevation = wave_elevation(self._components, x, y, time)
        scaled = (elevation / self._half_range + 1.0) * 0.5 * len(BAND_COLORS)
        return np.clip(np.floor(scaled), 0, len(BAND_COLORS) - 1).astype(int)

    def _publish(self, context) -> EventStatus:
        now = context.get_time()
        step = round(now / self._time_step)
        time = (step + 0.25) * self._time_step  # the visualiser's frame of the same step
        states = self.fleet_state_port.Eval(context).reshape(-1, STATE_SIZE)
        centre = self.centre(states)
        self._meshcat.SetTransform(
            f"{ROOT}/sea", RigidTransform([centre[0], centre[1], SURFACE_Z]), time
        )
        bands = self.bands(centre, now)
        for k in np.flatnonzero(bands != self._shown):
            if self._shown[k] >= 0:
                self._meshcat.SetProperty(self._path(k, self._shown[k]), "visible", False, time)
            self._meshcat.SetProperty(self._path(k, bands[k]), "visible", True, time)
        self._shown = bands
        return EventStatus.Succeeded()
