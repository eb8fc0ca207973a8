"""A sea as a sum of harmonic components, drawn from a seed (pure NumPy, portable arithmetic).

Follows MSS's ``waveDirectionalSpectrum.m`` (T. I. Fossen; Fossen 2021, §10.2):

- the band [ω_min, ω_max] is cut into F equal intervals Δω; in each, one frequency is drawn
  uniformly: ω_i = ω_min + (i + ½) Δω + (u_i − ½) Δω;
- without spreading every component travels along the main direction β0 (Δμ = 1, M = 1);
  with cos-2s spreading, D directions are drawn one in each of D intervals spanning ±π/2:
  μ_j = −π/2 + j Δμ + (u_j − ½) Δμ with Δμ = π/(D − 1), clipped to ±π/2, and
  M(μ) = cos^(2s) μ normalised so its trapezoidal integral over the μ_j is 1 (MSS: s = 1);
- amplitudes a_ij = √(2 S(ω_i) M(μ_j) Δω Δμ); phases φ_ij uniform in [0, 2π);
- deep water: wavenumbers k_i = ω_i² / g.

The uniform draws come from NumPy's ``Generator(PCG64(seed))`` (``random()``: 53 random bits
per draw, the same on every CPU), in this order: the F frequency offsets, the D direction
offsets (with spreading), the F·D phases. Component ``i·D + j`` has frequency i, direction j.

A component's phase at a point (x, y) and time t is θ = ω t + φ − (k_x x + k_y y), with
(k_x, k_y) = k (cos β, sin β): a vessel moving through the field sees it change at the
encounter frequency ω − k U cos(β − ψ), as MSS's ``waveForceRAO.m`` writes it.
"""

import math
from dataclasses import dataclass

import numpy as np

from usv_drake.model import ieee_math
from usv_drake.model.sea_state import WaveParams
from usv_drake.model.wave_spectra import GRAVITY, wave_spectrum

#: Quantities per component in :meth:`WaveComponents.as_vector`, in this order.
COMPONENT_FIELDS = ("frequency", "direction", "amplitude", "phase", "wavenumber_x", "wavenumber_y")


@dataclass(frozen=True)
class WaveComponents:
    """The harmonic components of a sea, each array of shape ``(K,)``.

    Attributes:
        frequency: ω (rad/s).
        direction: β, the direction it travels toward (rad, counter-clockwise from +x).
        amplitude: a (m).
        phase: φ (rad).
        wavenumber_x: k cos β (rad/m).
        wavenumber_y: k sin β (rad/m).
    """

    frequency: np.ndarray
    direction: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    wavenumber_x: np.ndarray
    wavenumber_y: np.ndarray

    @property
    def count(self) -> int:
        """K, the number of components."""
        return int(self.frequency.shape[0])

    def as_vector(self) -> np.ndarray:
        """The table as one vector, :data:`COMPONENT_FIELDS` one after the other (6K)."""
        return np.concatenate([getattr(self, name) for name in COMPONENT_FIELDS])

    @classmethod
    def from_vector(cls, vector: np.ndarray) -> "WaveComponents":
        """The table back from :meth:`as_vector` (views, no copy)."""
        vector = np.asarray(vector, dtype=float)
        count = vector.shape[0] // len(COMPONENT_FIELDS)
        parts = {
            name: vector[index * count : (index + 1) * count]
            for index, name in enumerate(COMPONENT_FIELDS)
        }
        return cls(**parts)


def _spectrum_parameters(waves: WaveParams) -> tuple[str, dict[str, float]]:
    """The :func:`wave_spectrum` name and keywords of a sea state."""
    hs, w0 = float(waves.hs), waves.peak()
    if waves.spectrum == "jonswap":
        return "jonswap", {"hs": hs, "w0": w0, "gamma": float(waves.gamma)}
    if waves.spectrum == "ittc":
        return "ittc", {"hs": hs, "t0": 2.0 * math.pi / w0}
    return waves.spectrum, {"hs": hs, "w0": w0}


def sea_spectrum(waves: WaveParams, omega: np.ndarray) -> np.ndarray:
    """The sea state's S(ω) (m² s), as :func:`wave_spectrum` gives it for its parameters.

    Args:
        waves: The sea state.
        omega: Frequencies (rad/s, ≥ 0).

    Returns:
        S(ω), the shape of ``omega``.
    """
    name, parameters = _spectrum_parameters(waves)
    return wave_spectrum(name, omega, **parameters)


def spreading_function(directions: np.ndarray, exponent: int) -> np.ndarray:
    """M(μ) ∝ cos^(2s) μ, normalised to a trapezoidal integral of 1 over ``directions``.

    Args:
        directions: Sorted relative directions μ_j in [−π/2, π/2] (rad), shape ``(D,)``.
        exponent: s (≥ 1).

    Returns:
        M(μ_j) (1/rad), shape ``(D,)``.
    """
    cosine = ieee_math.cos_array(directions)
    square = cosine * cosine
    weight = square
    for _ in range(exponent - 1):
        weight = weight * square
    integral = 0.0
    for j in range(directions.shape[0] - 1):  # trapezoids, in order
        integral = integral + 0.5 * (weight[j] + weight[j + 1]) * (
            directions[j + 1] - directions[j]
        )
    return weight / integral


def wave_components(waves: WaveParams) -> WaveComponents:
    """The components of a sea state, drawn from its seed (see the module docstring).

    Args:
        waves: A validated sea state with ``hs > 0``.

    Returns:
        Its components, ``K = frequencies × directions``.
    """
    generator = np.random.Generator(np.random.PCG64(int(waves.seed)))
    count = int(waves.frequencies)
    low, high = waves.band()
    step = (high - low) / count
    index = np.arange(count, dtype=float)
    frequency = low + index * step + step / 2.0 + (generator.random(count) - 0.5) * step
    if waves.spreading == "none":
        relative = np.zeros(1)
        spread = np.ones(1)
        direction_step = 1.0
    else:
        directions = int(waves.directions)
        direction_step = math.pi / (directions - 1)
        middle = -math.pi / 2.0 + np.arange(directions, dtype=float) * direction_step
        relative = middle + (generator.random(directions) - 0.5) * direction_step
        relative = np.minimum(np.maximum(relative, -math.pi / 2.0), math.pi / 2.0)
        spread = spreading_function(relative, int(waves.spreading_exponent))
    phase = 2.0 * math.pi * generator.random(count * relative.shape[0])

    # Component i·D + j: frequency i, direction j.
    spectrum = sea_spectrum(waves, frequency)
    energy = 2.0 * spectrum[:, None] * spread[None, :] * (step * direction_step)
    amplitude = np.sqrt(energy).reshape(-1)
    frequency_k = np.repeat(frequency, relative.shape[0])
    direction = np.tile(float(waves.direction) + relative, count)
    wavenumber = frequency_k * frequency_k / GRAVITY
    return WaveComponents(
        frequency=frequency_k,
        direction=direction,
        amplitude=amplitude,
        phase=phase,
        wavenumber_x=wavenumber * ieee_math.cos_array(direction),
        wavenumber_y=wavenumber * ieee_math.sin_array(direction),
    )


def component_phases(
    components: WaveComponents, x: np.ndarray, y: np.ndarray, time: np.ndarray | float
) -> np.ndarray:
    """Each component's phase θ = ω t + φ − (k_x x + k_y y) at points and times.

    Args:
        components: The sea's components (K).
        x: World x (m), any shape broadcasting with ``y`` and ``time``.
        y: World y (m).
        time: Simulation time (s).

    Returns:
        θ (rad), shape ``(K,) + broadcast shape``.
    """
    x, y, time = np.broadcast_arrays(
        np.asarray(x, dtype=float), np.asarray(y, dtype=float), np.asarray(time, dtype=float)
    )
    extra = (slice(None),) + (None,) * x.ndim
    temporal = components.frequency[extra] * time[None] + components.phase[extra]
    spatial = components.wavenumber_x[extra] * x[None] + components.wavenumber_y[extra] * y[None]
    return temporal - spatial


def sum_over_components(terms: np.ndarray) -> np.ndarray:
    """Σ_k terms[k], added in component order (no pairwise or BLAS reordering).

    The same vessel gives the same bits alone (``N = 1``) and in a fleet.

    Args:
        terms: Shape ``(K, ...)``.

    Returns:
        The sum, shape ``(...)``.
    """
    total = np.zeros(terms.shape[1:])
    for k in range(terms.shape[0]):
        total = total + terms[k]
    return total


#: Points evaluated at once by :func:`wave_elevation` (bounds its K × points work array).
_POINTS_PER_CHUNK = 4096


def wave_elevation(
    components: WaveComponents, x: np.ndarray, y: np.ndarray, time: np.ndarray | float
) -> np.ndarray:
    """The surface elevation η = Σ a cos θ at points and times (Fossen 2021, eq. 10.83).

    Args:
        components: The sea's components.
        x: World x (m), any shape broadcasting with ``y`` and ``time``.
        y: World y (m).
        time: Simulation time (s); an array gives a record.

    Returns:
        η (m, up), the broadcast shape.
    """
    x, y, time = np.broadcast_arrays(
        np.asarray(x, dtype=float), np.asarray(y, dtype=float), np.asarray(time, dtype=float)
    )
    flat = [np.ravel(value) for value in (x, y, time)]
    elevation = np.empty(flat[0].shape[0])
    amplitude = components.amplitude[:, None]
    for start in range(0, elevation.shape[0], _POINTS_PER_CHUNK):
        part = slice(start, start + _POINTS_PER_CHUNK)
        phases = component_phases(components, flat[0][part], flat[1][part], flat[2][part])
        elevation[part] = sum_over_components(amplitude * ieee_math.cos_array(phases))
    return elevation.reshape(x.shape)


def stokes_drift(components: WaveComponents) -> np.ndarray:
    """The mean surface Stokes drift of the sea, Σ ω a² (k_x, k_y) (deep water).

    For one deep-water component the Lagrangian mean velocity at the surface is ω k a²
    along its direction; for a sum of components the mean drift is the sum (the cross
    terms average out).

    Args:
        components: The sea's components.

    Returns:
        ``[u_s, v_s]`` (m/s, world frame).
    """
    weight = components.frequency * components.amplitude * components.amplitude
    rows = np.stack([weight * components.wavenumber_x, weight * components.wavenumber_y], axis=1)
    return sum_over_components(rows)
