"""First-order wave loads and mean drift on a hull in surge, sway and yaw (pure NumPy).

Follows MSS's ``waveForceRAO.m`` (T. I. Fossen; Fossen 2021, §10.2.4, eq. 10.96): the load
is the sum over the sea's components of the force RAO's amplitude and phase,

    τ(t) = Σ_k |H(ω_k, β_k − ψ)| a_k cos(θ_k + ∠H(ω_k, β_k − ψ)),

with the RAO interpolated in frequency (once, at the components' frequencies) and in the
relative direction β_k − ψ (every step), each on its real and imaginary parts, which avoids
unwrapping phases. Written on those parts it is Σ a_k (Re H cos θ_k − Im H sin θ_k).
θ_k = ω_k t + φ_k − k_k·p is the component's phase at the hull's position p
(:func:`~usv_drake.model.wave_components.component_phases`); a hull moving at speed U on
heading ψ sees it change at the encounter frequency ω_k − k_k U cos(β_k − ψ), MSS's
``Omega_e``. As in MSS, the RAO itself is the zero-speed table, looked up at the wave
frequency ω_k.

The second-order mean drift is the sum over components of each one's own mean (the
diagonal of the quadratic transfer function): τ̄ = Σ_k a_k² D(ω_k, β_k − ψ). The slowly
varying drift of component pairs is left out.

Every sum over components runs in component order (:func:`sum_over_components`), so one
hull gives the same bits alone and in a fleet.
"""

import math
from dataclasses import dataclass

import numpy as np

from usv_drake.model import ieee_math
from usv_drake.model.rao_table import ComponentRaos, RaoTable, interpolate_in_frequency
from usv_drake.model.wave_components import (
    WaveComponents,
    component_phases,
    sum_over_components,
)

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class WaveLoadModel:
    """A sea's components and a hull's RAOs interpolated at their frequencies.

    Attributes:
        components: The sea's components (K).
        raos: The hull's table at the components' frequencies.
        directions: The sea's distinct directions (rad), shape ``(S,)``.
        direction_of: Each component's index into ``directions``, shape ``(K,)``.
        first_row: Each component's first entry in ``raos.channels`` (``k·D``), ``(K, 1)``.
    """

    components: WaveComponents
    raos: ComponentRaos
    directions: np.ndarray
    direction_of: np.ndarray
    first_row: np.ndarray


def wave_load_model(components: WaveComponents, table: RaoTable) -> WaveLoadModel:
    """Prepares the loads of a sea on a hull (the frequency interpolation, done once).

    Args:
        components: The sea's components.
        table: The hull's RAO table.

    Returns:
        The prepared model.
    """
    raos = interpolate_in_frequency(table, components.frequency)
    directions, direction_of = np.unique(components.direction, return_inverse=True)
    rows = (np.arange(components.count) * raos.values.shape[1])[:, None]
    return WaveLoadModel(components, raos, directions, direction_of, rows)


def _relative_direction_values(model: WaveLoadModel, heading: np.ndarray) -> np.ndarray:
    """The RAO values at each component's direction relative to each hull, ``(9, K, N)``."""
    # The relative direction, its grid cell and weight depend on the component only through
    # its direction: computed once per distinct direction and hull, then spread.
    relative = np.mod(model.directions[:, None] - heading[None, :], _TWO_PI)
    position = relative / model.raos.direction_step
    cell = np.minimum(np.floor(position), model.raos.values.shape[1] - 2)
    weight = (position - cell)[model.direction_of]  # (K, N)
    below = cell.astype(np.intp)[model.direction_of] + model.first_row  # flat (k, j)
    above = below + 1
    keep = 1.0 - weight
    channels = model.raos.channels  # (9, K·D)
    result = np.empty((channels.shape[0],) + weight.shape)
    for channel in range(channels.shape[0]):
        table = channels[channel]
        result[channel] = keep * table.take(below) + weight * table.take(above)
    return result


def wave_loads(
    model: WaveLoadModel, x: np.ndarray, y: np.ndarray, heading: np.ndarray, time: float
) -> tuple[np.ndarray, np.ndarray]:
    """The first-order wave load and the mean drift on hulls, in their body frames.

    Args:
        model: The sea and the hull's RAOs.
        x: World x of the hulls' origins (m), shape ``(N,)``.
        y: World y (m), shape ``(N,)``.
        heading: Headings ψ (rad, counter-clockwise from +x), shape ``(N,)``.
        time: Simulation time (s).

    Returns:
        ``(first_order, drift)``, each ``[X, Y, N]`` (N, N, N m) per hull, shape ``(N, 3)``.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    heading = np.asarray(heading, dtype=float)
    components = model.components
    phases = component_phases(components, x, y, time)  # (K, N)
    values = _relative_direction_values(model, heading)  # (9, K, N)
    amplitude = components.amplitude[:, None]
    cosine = amplitude * ieee_math.cos_array(phases)
    sine = amplitude * ieee_math.sin_array(phases)
    square = amplitude * amplitude
    terms = np.empty(phases.shape + (6,))  # (K, N, 6): first order, then drift
    for dof in range(3):
        terms[..., dof] = values[dof] * cosine - values[3 + dof] * sine
        terms[..., 3 + dof] = square * values[6 + dof]
    total = sum_over_components(terms)
    return total[:, 0:3], total[:, 3:6]


def total_wave_load(
    model: WaveLoadModel, x: np.ndarray, y: np.ndarray, heading: np.ndarray, time: float
) -> np.ndarray:
    """First-order load plus mean drift, ``[X, Y, N]`` per hull, shape ``(N, 3)``.

    Args:
        model: The sea and the hull's RAOs.
        x: World x of the hulls' origins (m), shape ``(N,)``.
        y: World y (m), shape ``(N,)``.
        heading: Headings ψ (rad), shape ``(N,)``.
        time: Simulation time (s).

    Returns:
        The load in each hull's body frame.
    """
    first, drift = wave_loads(model, x, y, heading, time)
    return first + drift
