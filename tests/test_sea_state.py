"""A seeded sea: its components, its elevation record against its spectrum, its checks."""

import math

import numpy as np
import pytest
from scipy.integrate import simpson
from scipy.signal import welch

from usv_drake import load_scenario, scenario_from_yaml
from usv_drake.errors import InputError
from usv_drake.model.sea_state import WaveParams
from usv_drake.model.wave_components import (
    WaveComponents,
    sea_spectrum,
    spreading_function,
    stokes_drift,
    wave_components,
    wave_elevation,
)
from usv_drake.model.wave_spectra import GRAVITY

# A PM-shaped (ITTC) sea of the Otter's scale: Hs 0.5 m, T0 = 2π/1.6 s, 500 frequencies
# over 0.6–4.8 rad/s (the 5 %–95 % energy band is 1.33–3.19 rad/s). Record: 4 h at 4 Hz.
# Welch with 256-sample (64 s) segments: 0.098 rad/s bins, each holding about 12
# components, and 449 half-overlapping segments. Over seeds 1–5 its largest deviation in
# the band is 3–6 %; seed 2's is 2.9 %. (A peaked JONSWAP is smeared by a 0.1 rad/s bin at
# its peak by about 10 %: its height is checked below, its spectrum here is not.)
RECORD_SEA = WaveParams(
    spectrum="ittc",
    hs=0.5,
    peak_frequency=1.6,
    frequencies=500,
    min_frequency=0.6,
    max_frequency=4.8,
    seed=2,
)


def _energy_band(waves, fraction=0.90):
    omega = np.linspace(0.0, 40.0, 400_001)
    spectrum = sea_spectrum(waves, omega)
    cumulative = np.cumsum(spectrum) / np.sum(spectrum)
    tail = (1.0 - fraction) / 2.0
    return omega[np.searchsorted(cumulative, tail)], omega[np.searchsorted(cumulative, 1 - tail)]


def test_elevation_record_has_the_significant_height_and_the_spectrum():
    components = wave_components(RECORD_SEA)
    dt = 0.25
    time = np.arange(0.0, 4 * 3600.0, dt)
    elevation = wave_elevation(components, 0.0, 0.0, time)
    assert time[-1] >= 3600.0
    assert abs(4.0 * elevation.std() / RECORD_SEA.hs - 1.0) <= 0.03
    frequency, density = welch(elevation, fs=1.0 / dt, nperseg=256)
    omega = 2.0 * np.pi * frequency
    low, high = _energy_band(RECORD_SEA)
    band = (omega >= low) & (omega <= high)
    assert band.sum() >= 15
    measured = density[band] / (2.0 * np.pi)  # per Hz → per rad/s
    expected = sea_spectrum(RECORD_SEA, omega[band])
    assert np.max(np.abs(measured / expected - 1.0)) <= 0.10


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_peaked_jonswap_record_has_the_significant_height(seed):
    waves = WaveParams(hs=0.4, peak_frequency=2.0, gamma=3.3, frequencies=400, seed=seed)
    time = np.arange(0.0, 3600.0, 0.25)
    elevation = wave_elevation(wave_components(waves), 3.0, -2.0, time)
    assert abs(4.0 * elevation.std() / waves.hs - 1.0) <= 0.03


def test_amplitudes_carry_the_spectrum_energy():
    waves = WaveParams(hs=0.5, peak_frequency=1.6, frequencies=1000, seed=4)
    components = wave_components(waves)
    omega = np.linspace(0.0, 4 * 1.6, 200_001)
    m0 = simpson(sea_spectrum(waves, omega), x=omega)
    energy = np.sum(components.amplitude**2) / 2.0
    assert energy == pytest.approx(m0, rel=0.01)


def test_components_lie_one_in_each_frequency_interval():
    waves = WaveParams(hs=1.0, peak_frequency=1.0, frequencies=40, seed=9)
    components = wave_components(waves)
    step = 4.0 / 40
    index = np.floor(components.frequency / step)
    assert np.array_equal(index, np.arange(40))
    assert np.all(components.direction == 0.0)
    k = components.frequency**2 / GRAVITY
    assert np.allclose(components.wavenumber_x, k) and np.all(components.wavenumber_y == 0.0)
    assert np.all((components.phase >= 0.0) & (components.phase < 2.0 * np.pi))


def test_the_same_seed_gives_the_same_bytes_and_another_seed_others():
    waves = WaveParams(hs=0.5, peak_period=4.0, spreading="cos2s", directions=6, seed=11)
    first, again = wave_components(waves), wave_components(waves)
    assert first.as_vector().tobytes() == again.as_vector().tobytes()
    waves.seed = 12
    assert first.as_vector().tobytes() != wave_components(waves).as_vector().tobytes()


def test_spreading_spans_the_half_plane_and_integrates_to_one():
    waves = WaveParams(
        hs=0.5, peak_period=4.0, direction=1.0, spreading="cos2s", directions=9, seed=3
    )
    components = wave_components(waves)
    assert components.count == 100 * 9
    relative = components.direction[:9] - 1.0
    assert np.all(np.abs(relative) <= np.pi / 2.0)
    assert np.all(np.diff(relative) > 0.0)
    weight = spreading_function(relative, 1)
    trapezoids = np.sum(0.5 * (weight[1:] + weight[:-1]) * np.diff(relative))
    assert trapezoids == pytest.approx(1.0, rel=1e-12)
    # cos-2s with s = 2 is narrower: more of the weight within ±π/4.
    wide, narrow = spreading_function(relative, 1), spreading_function(relative, 2)
    inner = np.abs(relative) < np.pi / 4
    assert np.sum(narrow[inner]) / np.sum(narrow) > np.sum(wide[inner]) / np.sum(wide)


def test_a_point_alone_and_in_a_crowd_gives_the_same_bits():
    components = wave_components(WaveParams(hs=0.5, peak_period=3.0, seed=5))
    x = np.linspace(-50.0, 50.0, 7)
    y = np.linspace(20.0, -20.0, 7)
    together = wave_elevation(components, x, y, 12.3)
    alone = [wave_elevation(components, x[i : i + 1], y[i : i + 1], 12.3)[0] for i in range(7)]
    assert together.tobytes() == np.array(alone).tobytes()


def test_a_moving_point_sees_the_encounter_frequency():
    # One component: a point moving at U along the wave direction sees ω − k U.
    components = WaveComponents(
        frequency=np.array([2.0]),
        direction=np.array([0.0]),
        amplitude=np.array([0.1]),
        phase=np.array([0.3]),
        wavenumber_x=np.array([4.0 / GRAVITY]),
        wavenumber_y=np.array([0.0]),
    )
    speed = 1.5
    time = np.linspace(0.0, 20.0, 11)
    moving = wave_elevation(components, speed * time, 0.0, time)
    encounter = 2.0 - 4.0 / GRAVITY * speed
    assert np.allclose(moving, 0.1 * np.cos(encounter * time + 0.3), atol=1e-14)


def test_stokes_drift_of_one_component_is_omega_k_a_squared():
    omega, amplitude, direction = 2.0, 0.2, 0.5
    k = omega * omega / GRAVITY
    components = WaveComponents(
        frequency=np.array([omega]),
        direction=np.array([direction]),
        amplitude=np.array([amplitude]),
        phase=np.array([0.0]),
        wavenumber_x=np.array([k * math.cos(direction)]),
        wavenumber_y=np.array([k * math.sin(direction)]),
    )
    drift = stokes_drift(components)
    speed = omega * k * amplitude * amplitude
    assert drift == pytest.approx([speed * math.cos(direction), speed * math.sin(direction)])


BASE = """
name: sea
vessels:
  - {name: usv_1, pose: [0, 0, 0], offset: [0, 0]}
  - {name: usv_2, pose: [-2, 0, 0], offset: [-2, 0]}
adjacency: [[0, 0], [1, 0]]
goal: [20, 0]
"""


def _problems(waves_yaml):
    try:
        scenario_from_yaml(BASE + f"environment:\n  waves: {waves_yaml}\n", "sea.yaml")
    except InputError as error:
        return [(p.key, p.message) for p in error.problems]
    return []


@pytest.mark.parametrize(
    ("waves", "key", "words"),
    [
        ("{hs: 0.5}", "environment.waves", "exactly one of peak_frequency and peak_period"),
        (
            "{hs: 0.5, peak_frequency: 1, peak_period: 6}",
            "environment.waves",
            "exactly one",
        ),
        ("{hs: 0.5, peak_period: 4, spectrum: pm}", "environment.waves.spectrum", "must be one"),
        ("{hs: -1, peak_period: 4}", "environment.waves.hs", "from 0 to 20"),
        ("{hs: 0.5, peak_period: 4, gamma: 0.5}", "environment.waves.gamma", "0 (DNV"),
        ("{hs: 0.5, peak_period: 4, frequencies: 5000}", "environment.waves.frequencies", "2048"),
        (
            "{hs: 0.5, peak_period: 4, frequencies: 1000, spreading: cos2s, directions: 8}",
            "environment.waves.frequencies",
            "8000 components",
        ),
        (
            "{hs: 0.5, peak_period: 4, min_frequency: 5, max_frequency: 4}",
            "environment.waves.max_frequency",
            "must exceed",
        ),
        ("{hs: 0.5, peak_period: 4, spreading: cos3s}", "environment.waves.spreading", "cos2s"),
        ("{hs: 0.5, peak_period: 4, seed: -1}", "environment.waves.seed", "from 0"),
    ],
)
def test_bad_sea_states_are_refused_with_their_key(waves, key, words):
    problems = _problems(waves)
    assert any(k == key and words in message for k, message in problems), problems


def test_a_good_sea_state_loads_and_the_default_is_calm():
    assert _problems("{hs: 0.5, peak_period: 4, spreading: cos2s, directions: 8}") == []
    assert load_scenario("scenarios/paper_otter.yaml").environment.waves.is_calm()


def test_the_sea_system_outputs_its_table_and_the_elevation_at_each_vessel():
    from usv_drake.systems.sea import Sea

    components = wave_components(WaveParams(hs=0.5, peak_period=3.0, frequencies=30, seed=1))
    sea = Sea(components, 2)
    context = sea.CreateDefaultContext()
    context.SetTime(7.5)
    states = np.array([[1.0, 2.0, 0.0, 0.0, 0.0], [-3.0, 4.0, 1.0, 0.0, 0.0]])
    sea.fleet_state_port.FixValue(context, states.ravel())
    table = sea.wave_components_port.Eval(context)
    assert table.tobytes() == components.as_vector().tobytes()
    rebuilt = WaveComponents.from_vector(table)
    assert rebuilt.amplitude.tobytes() == components.amplitude.tobytes()
    elevation = sea.wave_elevation_port.Eval(context)
    expected = wave_elevation(components, states[:, 0], states[:, 1], 7.5)
    assert elevation.tobytes() == expected.tobytes()
