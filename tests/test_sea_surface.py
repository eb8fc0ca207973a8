"""The sea's surface in Meshcat: tiles around the fleet, one band visible per cell."""

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams

from usv_drake import load_scenario, simulate
from usv_drake.model.sea_state import WaveParams
from usv_drake.model.wave_components import wave_components, wave_elevation
from usv_drake.systems.sea_surface import BAND_COLORS, SeaSurface


def test_each_tile_takes_the_band_of_its_elevation():
    components = wave_components(WaveParams(hs=0.4, peak_period=3.0, frequencies=30, seed=2))
    surface = SeaSurface(
        Meshcat(MeshcatParams(host="localhost", port=0)), components, 2, 0.1, 0.4, cell=2.0, cells=6
    )
    states = np.array([[10.3, -4.9, 0, 0, 0], [14.1, -1.2, 0, 0, 0]], dtype=float)
    centre = surface.centre(states)
    assert centre.tolist() == [12.0, -4.0]  # the mean (12.2, -3.05), snapped to 2 m cells
    bands = surface.bands(centre, 4.0)
    assert bands.shape == (36,) and set(bands) <= set(range(len(BAND_COLORS)))
    offsets = (np.arange(6) - 2.5) * 2.0
    x, y = np.meshgrid(12.0 + offsets, -4.0 + offsets, indexing="ij")
    elevation = wave_elevation(components, x.ravel(), y.ravel(), 4.0)
    # Troughs in the lowest bands, crests in the highest: bands rise with the elevation.
    order = np.argsort(elevation)
    assert np.all(np.diff(bands[order]) >= 0)
    assert bands[order[0]] < bands[order[-1]]


def test_a_run_with_a_view_draws_the_sea_and_its_results_do_not_change():
    scenario = load_scenario("scenarios/otter_waves.yaml", overrides=["steps=12"])
    meshcat = Meshcat(MeshcatParams(host="localhost", port=0))
    seen = simulate(scenario, meshcat=meshcat, progress=False)
    assert meshcat.HasPath("/usv_drake/sea/0/0")
    assert seen.states.tobytes() == simulate(scenario, progress=False).states.tobytes()
