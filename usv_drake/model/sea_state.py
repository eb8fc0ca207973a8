"""A sea state: the scenario's ``environment.waves`` and the checks that relate its values.

A sea is a spectrum (:mod:`usv_drake.model.wave_spectra`) with a significant height and a
peak, a main direction the waves travel toward (rad, counter-clockwise from the world
``+x``, as the current's), an optional spreading about it, how many harmonic components
represent it, and the seed their random frequencies, directions and phases come from
(:mod:`usv_drake.model.wave_components`). ``hs: 0`` (the default) is calm water.
"""

import math
from dataclasses import dataclass

from usv_drake.model.constraints import Constraint, at_least, between, constrained, finite, one_of
from usv_drake.model.wave_spectra import SPECTRUM_NAMES

#: The spreading functions: none (every component along the main direction) or MSS's
#: ``waveDirectionalSpectrum`` cos-2s form, M(μ) ∝ cos^(2s) μ on |μ| ≤ π/2.
SPREADINGS = ("none", "cos2s")

#: Most harmonic components (frequencies × directions): every step sums each at every vessel.
MAX_WAVE_COMPONENTS = 4096
#: Most frequencies, and most directions, of a sea.
MAX_WAVE_FREQUENCIES = 2048
MAX_WAVE_DIRECTIONS = 64
#: Largest significant height accepted (m): far beyond what a small USV meets, and beyond
#: where linear (Airy) waves describe a sea of a given peak.
MAX_SIGNIFICANT_HEIGHT = 20.0

_WHY = "a bound on work; raise it in usv_drake/model/sea_state.py if you mean it"


@dataclass
class WaveParams:
    """A sea state (irregular, linear waves on deep water).

    Attributes:
        spectrum: ``jonswap``, ``torsethaugen`` or ``ittc`` (MSS's ``waveSpectrum.m``).
        hs: Significant wave height Hs = 4 √m0 (m); 0 is calm water.
        peak_frequency: Peak (modal) frequency ω0 (rad/s); give it or ``peak_period``.
        peak_period: Peak (modal) period T0 = 2π/ω0 (s).
        gamma: JONSWAP's peakedness (1–7), or 0 for DNV's formula.
        direction: Main direction the waves travel toward (rad, counter-clockwise from +x).
        spreading: ``none`` or ``cos2s`` (spread over ±π/2 about the main direction).
        spreading_exponent: The ``s`` of cos-2s (MSS uses 1).
        frequencies: Number of frequency intervals (one random frequency in each).
        directions: Number of directions when spread (ignored for ``none``).
        max_frequency: Upper end of the frequency band (rad/s); default 4 ω0.
        min_frequency: Lower end of the frequency band (rad/s).
        seed: Seed of the PCG64 generator that draws frequencies, directions and phases.
    """

    spectrum: str = one_of("jonswap", SPECTRUM_NAMES)
    hs: float = constrained(
        0.0, Constraint(minimum=0.0, maximum=MAX_SIGNIFICANT_HEIGHT, unit="m", why="")
    )
    peak_frequency: float | None = constrained(
        None, Constraint(positive=True, maximum=100.0, unit="rad/s")
    )
    peak_period: float | None = constrained(
        None, Constraint(positive=True, maximum=1000.0, unit="s")
    )
    gamma: float = constrained(3.3, Constraint(minimum=0.0, maximum=7.0))
    direction: float = finite(0.0)
    spreading: str = one_of("none", SPREADINGS)
    spreading_exponent: int = at_least(1, 1, 32)
    frequencies: int = at_least(100, 1, MAX_WAVE_FREQUENCIES, why=_WHY)
    directions: int = at_least(8, 2, MAX_WAVE_DIRECTIONS, why=_WHY)
    max_frequency: float | None = constrained(
        None, Constraint(positive=True, maximum=100.0, unit="rad/s")
    )
    min_frequency: float = constrained(0.0, Constraint(minimum=0.0, maximum=100.0, unit="rad/s"))
    seed: int = between(0, 0, 2**63 - 1)

    def is_calm(self) -> bool:
        """No waves (``hs`` is 0)."""
        return self.hs == 0

    def peak(self) -> float:
        """ω0 (rad/s), from ``peak_frequency`` or ``peak_period``."""
        if self.peak_frequency is not None:
            return float(self.peak_frequency)
        return 2.0 * math.pi / float(self.peak_period)

    def direction_count(self) -> int:
        """How many directions the sea's components take (1 without spreading)."""
        return 1 if self.spreading == "none" else int(self.directions)

    def band(self) -> tuple[float, float]:
        """The frequency band ``(min, max)`` (rad/s) the components are drawn in."""
        top = 4.0 * self.peak() if self.max_frequency is None else float(self.max_frequency)
        return float(self.min_frequency), top


def wave_problems(waves: WaveParams, path: str = "environment.waves") -> list[tuple[str, str]]:
    """What relates several of a sea's values wrongly (each value alone is checked already).

    Args:
        waves: The sea state, its fields type-checked and within their bounds.
        path: Its key path, for the messages.

    Returns:
        ``(key, message)`` pairs; empty when the sea can be built.
    """
    if waves.is_calm():
        return []
    problems = []
    if (waves.peak_frequency is None) == (waves.peak_period is None):
        problems.append((path, "give exactly one of peak_frequency and peak_period"))
        return problems
    if waves.spectrum == "jonswap" and 0.0 < waves.gamma < 1.0:
        problems.append(
            (f"{path}.gamma", f"must be 0 (DNV's formula) or 1 to 7, got {waves.gamma}")
        )
    low, high = waves.band()
    if not high > low:
        problems.append(
            (f"{path}.max_frequency", f"must exceed min_frequency {low} rad/s, got {high:g}")
        )
    count = waves.frequencies * waves.direction_count()
    if count > MAX_WAVE_COMPONENTS:
        problems.append(
            (
                f"{path}.frequencies",
                f"{waves.frequencies} frequencies × {waves.direction_count()} directions = "
                f"{count} components, more than {MAX_WAVE_COMPONENTS} ({_WHY})",
            )
        )
    return problems
