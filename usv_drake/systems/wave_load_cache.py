"""A plant's wave loads from the sea's component table, prepared once per table."""

import numpy as np

from usv_drake.model.rao_table import RaoTable
from usv_drake.model.wave_components import WaveComponents
from usv_drake.model.wave_loads import WaveLoadModel, total_wave_load, wave_load_model


class WaveLoadCache:
    """Turns the ``wave_components`` a plant reads into loads on its hulls.

    The RAOs are interpolated at the components' frequencies once per distinct table (as
    MSS's ``waveForceRAO.m`` keeps them), not every step.

    Args:
        raos: The hull's wave RAO table.
    """

    def __init__(self, raos: RaoTable):
        self._raos = raos
        self._table: np.ndarray | None = None
        self._model: WaveLoadModel | None = None

    def load(self, table: np.ndarray, states: np.ndarray, time: float) -> np.ndarray:
        """First-order load plus mean drift on hulls in states ``(N, 8)``, shape ``(N, 3)``.

        Args:
            table: The sea's components, as ``WaveComponents.as_vector`` lays them out.
            states: Otter states ``[x, y, ψ, u, v, r, n₁, n₂]``, shape ``(N, 8)``.
            time: Simulation time (s).

        Returns:
            ``[X, Y, N]`` per hull, in its body frame.
        """
        if self._model is None or not np.array_equal(table, self._table):
            self._table = np.array(table, copy=True)
            components = WaveComponents.from_vector(self._table)
            self._model = wave_load_model(components, self._raos)
        return total_wave_load(self._model, states[:, 0], states[:, 1], states[:, 2], time)
