"""Wave spectra S(ω) as Fossen's MSS defines them (pure NumPy, portable arithmetic).

One function per spectrum, each re-derived from the equations stated in MSS's
``LIBRARY/environment/waveSpectrum.m`` and ``torsetSpectrum.m`` (T. I. Fossen, MIT
licence), and :func:`wave_spectrum`, the public entry point that takes a spectrum by name
and MSS's parameters by keyword.

Units: ω in rad/s, S(ω) in m² s, Hs in m, periods in s. ``g = 9.81 m/s²`` as in MSS's
``mssConstants``. Every transcendental goes through :mod:`usv_drake.model.ieee_math`, so a
spectrum (and the wave amplitudes drawn from it) has the same bits on every machine; a
non-integer power ``x**y`` is written ``exp(y log x)``.

At ω = 0 every spectrum here is 0 (its limit; MSS evaluates ω = 1e-4 instead, where each
already underflows to 0).
"""

import math
from collections.abc import Callable

import numpy as np

from usv_drake.model import ieee_math

#: Acceleration of gravity (m/s²), MSS's ``mssConstants().g``.
GRAVITY = 9.81

# JONSWAP's peak widths below and above the peak frequency (MSS, DNV-RP-C205).
_SIGMA_BELOW_PEAK = 0.07
_SIGMA_ABOVE_PEAK = 0.09


def _power(base: float, exponent: float) -> float:
    """``base ** exponent`` for ``base ≥ 0`` through ieee_math (``0 ** y = 0`` for y > 0)."""
    if base == 0.0:
        return 0.0
    return ieee_math.exp(exponent * ieee_math.log(base))


def _power_array(base: np.ndarray, exponent: float) -> np.ndarray:
    """``base ** exponent`` elementwise, for ``base > 0``, through ieee_math."""
    return ieee_math.exp_array(exponent * ieee_math.log_array(base))


# Stirling's series ln Γ(z) = (z − ½) ln z − z + ½ ln 2π + Σ B₂ₖ / (2k (2k−1) z^(2k−1)).
_STIRLING_COEFFICIENTS = (
    1.0 / 12.0,
    -1.0 / 360.0,
    1.0 / 1260.0,
    -1.0 / 1680.0,
    1.0 / 1188.0,
    -691.0 / 360360.0,
)


def gamma_function(x: float) -> float:
    """Euler's Γ(x) for x > 0, from ieee_math's exp and log only.

    Stirling's series for ln Γ(z) with z = x + n ≥ 12 (six correction terms, error below
    1e-17 there), then Γ(x) = Γ(z) / (x (x+1) … (x+n-1)). Relative error a few ulps of ln Γ(z):
    below 1e-14 for x ≤ 12 (Torsethaugen's arguments are about 0.7).

    Args:
        x: The argument (> 0).

    Returns:
        Γ(x).
    """
    if not x > 0.0:
        raise ValueError(f"gamma_function needs x > 0, got {x!r}")
    product = 1.0
    z = x
    while z < 12.0:
        product = product * z
        z = z + 1.0
    inverse = 1.0 / z
    inverse2 = inverse * inverse
    series = 0.0
    for coefficient in reversed(_STIRLING_COEFFICIENTS):  # Horner in 1/z², highest first
        series = coefficient + inverse2 * series
    series = inverse * series
    log_gamma = (z - 0.5) * ieee_math.log(z) - z + 0.5 * ieee_math.log(2.0 * math.pi) + series
    return ieee_math.exp(log_gamma) / product


def _checked_frequencies(omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``omega`` as a float64 array and the mask of its positive entries."""
    omega = np.asarray(omega, dtype=float)
    if not np.all(np.isfinite(omega)) or np.any(omega < 0.0):
        raise ValueError("wave frequencies omega must be finite and ≥ 0 rad/s")
    return omega, omega > 0.0


def pierson_moskowitz_form(omega: np.ndarray, a: float, b: float) -> np.ndarray:
    """The two-parameter form S(ω) = A ω⁻⁵ exp(−B / ω⁴) (MSS's Bretschneider, type 1).

    Args:
        omega: Frequencies (rad/s, ≥ 0), any shape.
        a: A (m² s⁻⁴).
        b: B (s⁻⁴).

    Returns:
        S(ω) (m² s), the shape of ``omega``.
    """
    omega, positive = _checked_frequencies(omega)
    spectrum = np.zeros_like(omega)
    w = omega[positive]
    w2 = w * w
    w4 = w2 * w2
    spectrum[positive] = a / (w4 * w) * ieee_math.exp_array(-b / w4)
    return spectrum


def ittc_spectrum(
    omega: np.ndarray, hs: float, t0: float | None = None, t1: float | None = None
) -> np.ndarray:
    """The ITTC-modified Pierson–Moskowitz spectrum (MSS types 3 and 4).

    With the modal period T0 = 2π/ω0: A = 487 Hs² / T0⁴, B = 1949 / T0⁴. With the mean
    period T1 = 2π m0/m1: A = 173 Hs² / T1⁴, B = 691 / T1⁴. Then
    S(ω) = A ω⁻⁵ exp(−B / ω⁴) (Lloyd 1998; Fossen 2021).

    Args:
        omega: Frequencies (rad/s, ≥ 0).
        hs: Significant wave height Hs = 4 √m0 (m).
        t0: Modal period (s); give exactly one of ``t0`` and ``t1``.
        t1: Mean wave period (s).

    Returns:
        S(ω) (m² s).
    """
    if (t0 is None) == (t1 is None):
        raise ValueError("the ittc spectrum takes exactly one of t0 and t1")
    if t0 is not None:
        scale_a, scale_b, period = 487.0, 1949.0, t0
    else:
        scale_a, scale_b, period = 173.0, 691.0, t1
    period2 = period * period
    period4 = period2 * period2
    return pierson_moskowitz_form(omega, scale_a * hs * hs / period4, scale_b / period4)


def dnv_peakedness(hs: float, w0: float) -> float:
    """JONSWAP's peakedness γ from DNV-RP-C205 (MSS's choice when ``gamma = 0``).

    With k = 2π / (ω0 √Hs): γ = 5 for k ≤ 3.6, exp(5.75 − 1.15 k) for k ≤ 5, else 1.

    Args:
        hs: Significant wave height (m).
        w0: Peak frequency (rad/s).

    Returns:
        γ.
    """
    root = math.sqrt(hs)
    k = math.inf if root == 0.0 else 2.0 * math.pi / (w0 * root)
    if k <= 3.6:
        return 5.0
    if k <= 5.0:
        return ieee_math.exp(5.75 - 1.15 * k)
    return 1.0


def jonswap_spectrum(omega: np.ndarray, hs: float, w0: float, gamma: float) -> np.ndarray:
    """The JONSWAP spectrum with DNV's normalisation (MSS type 7).

    S(ω) = (1 − 0.287 ln γ) · α g² ω⁻⁵ exp(−(5/4)(ω0/ω)⁴) · γ^exp(−(ω − ω0)² / (2 σ² ω0²)),
    with α = (5/16) Hs² ω0⁴ / g², σ = 0.07 for ω < ω0 and 0.09 otherwise (DNV-RP-C205).

    Args:
        omega: Frequencies (rad/s, ≥ 0).
        hs: Significant wave height (m).
        w0: Peak (modal) frequency (rad/s).
        gamma: Peakedness γ, from 1 to 7; 0 chooses DNV's formula (:func:`dnv_peakedness`).

    Returns:
        S(ω) (m² s).
    """
    if gamma == 0.0:
        gamma = dnv_peakedness(hs, w0)
    elif not 1.0 <= gamma <= 7.0:
        raise ValueError(f"jonswap gamma must be 0 (DNV's formula) or from 1 to 7, got {gamma!r}")
    omega, positive = _checked_frequencies(omega)
    w = omega[positive]
    w0_2 = w0 * w0
    alpha_g2 = (5.0 / 16.0) * hs * hs * w0_2 * w0_2  # α g²
    ratio = w0 / w
    ratio2 = ratio * ratio
    w2 = w * w
    s1 = alpha_g2 / (w2 * w2 * w) * ieee_math.exp_array(-1.25 * (ratio2 * ratio2))
    sigma = np.where(w < w0, _SIGMA_BELOW_PEAK, _SIGMA_ABOVE_PEAK)
    offset = w - w0
    width = sigma * w0
    peak = ieee_math.exp_array(-(offset * offset) / (2.0 * (width * width)))
    log_gamma = ieee_math.log(gamma)
    s2 = ieee_math.exp_array(peak * log_gamma)  # γ ** peak
    spectrum = np.zeros_like(omega)
    spectrum[positive] = (1.0 - 0.287 * log_gamma) * s1 * s2
    return spectrum


def _torsethaugen_shape_factors(n: float, m: float) -> tuple[float, float]:
    """Torsethaugen's f1(n, m) and f2(n, m) of the γ normalisation A_γ = (1 + f1 ln^f2 γ)/γ."""
    b1 = 2.0 * _power(m, 0.28) - 5.3
    c1 = -1.45 * _power(m, 0.1) + 0.96
    a2 = 2.2 / _power(m, 3.3) + 0.57
    b2 = -0.58 * _power(m, 0.37) + 0.53
    c2 = -1.04 / _power(m, 1.9) + 0.94
    f1 = 4.1 * _power(n - b1, c1)
    f2 = a2 * _power(n, b2) + c2
    return f1, f2


def _torsethaugen_g0(n: float, m: float) -> float:
    """Torsethaugen's G0 = 1 / ((1/m) Γ((n−1)/m) (n/m)^(−(n−1)/m))."""
    argument = (n - 1.0) / m
    return 1.0 / ((1.0 / m) * gamma_function(argument) * _power(n / m, -argument))


def _torsethaugen_gamma_factor(gamma: float, n: float, m: float) -> float:
    """A_γ = (1 + f1 (ln γ)^f2) / γ, for γ ≥ 1."""
    if gamma < 1.0:
        raise ValueError(
            "torsethaugen parameters outside the spectrum's validity range "
            f"(peakedness {gamma:.3g} < 1); MSS returns zeros there"
        )
    f1, f2 = _torsethaugen_shape_factors(n, m)
    return (1.0 + f1 * _power(ieee_math.log(gamma), f2)) / gamma


def _torsethaugen_peak(
    frequency_hz: np.ndarray, tp: float, hs: float, n: float, m: float, gamma: float
) -> np.ndarray:
    """One peak of Torsethaugen's spectrum, as a density in ω (m² s)."""
    fn = frequency_hz * tp
    sigma2 = np.where(fn < 1.0, 2.0 * 0.07 * 0.07, 2.0 * 0.09 * 0.09)
    offset = fn - 1.0
    peak = ieee_math.exp_array(-(offset * offset) / sigma2)
    gamma_f = ieee_math.exp_array(peak * ieee_math.log(gamma))  # γ ** peak
    log_fn = ieee_math.log_array(fn)
    shape = ieee_math.exp_array(-n * log_fn) * ieee_math.exp_array(
        -(n / m) * ieee_math.exp_array(-m * log_fn)
    )
    scale = _torsethaugen_g0(n, m) * _torsethaugen_gamma_factor(gamma, n, m) * (tp * hs * hs) / 16.0
    return scale * shape * gamma_f / (2.0 * math.pi)


def torsethaugen_spectrum(omega: np.ndarray, hs: float, w0: float) -> np.ndarray:
    """Torsethaugen's two-peaked spectrum (wind sea and swell; MSS type 8).

    Follows Torsethaugen (1996), SINTEF STF22 A96204, as MSS's ``torsetSpectrum.m`` states
    it: with Tp = 2π/ω0 and T_f = 6.6 Hs^(1/3), the sea is wind-dominated for Tp < T_f and
    swell-dominated otherwise; each case splits Hs into a wind-sea and a swell height and
    peak period, and S is the sum of two generalised JONSWAP peaks
    S_j(f) = G0 A_γ f_n^(−n) exp(−(n/m) f_n^(−m)) γ^exp(−(f_n−1)²/(2σ²)) Tp_j Hs_j²/16 / 2π
    with f_n = f Tp_j, σ = 0.07 below the peak and 0.09 above.

    Args:
        omega: Frequencies (rad/s, ≥ 0).
        hs: Significant wave height (m); Hs ≤ 0 gives 0 everywhere.
        w0: Peak frequency (rad/s).

    Returns:
        S(ω) (m² s).
    """
    omega, positive = _checked_frequencies(omega)
    spectrum = np.zeros_like(omega)
    if hs <= 0.0:
        return spectrum
    tp = 2.0 * math.pi / w0
    tf = 6.6 * _power(hs, 1.0 / 3.0)
    n_base = 0.5 * math.sqrt(hs) + 3.2
    if tp < tf:  # wind sea dominates
        tl = 2.0 * math.sqrt(hs)
        eps1 = (tf - tp) / (tf - tl)
        ratio = eps1 / 0.5
        rpw = 0.3 * ieee_math.exp(-(ratio * ratio)) + 0.7
        hs_wind, hs_swell = rpw * hs, math.sqrt(1.0 - rpw * rpw) * hs
        tp_wind, tp_swell = tp, tf + 2.0
        steepness = (2.0 * math.pi / GRAVITY) * hs_wind / (tp * tp)
        gamma_wind = 35.0 * (1.0 + 3.5 * ieee_math.exp(-hs)) * _power(steepness, 0.857)
        gamma_swell = 1.0
        n_wind = n_swell = n_base
        m_wind = m_swell = 4.0
    else:  # swell dominates
        epsu = (tp - tf) / (25.0 - tf)
        ratio = epsu / 0.3
        rps = 0.4 * ieee_math.exp(-(ratio * ratio)) + 0.6
        hs_swell, hs_wind = rps * hs, math.sqrt(1.0 - rps * rps) * hs
        tp_swell = tp
        n_wind = n_swell = n_base
        m_swell = 4.0
        m_wind = 4.0 * (1.0 - 0.7 * ieee_math.exp(-hs / 3.0))
        s4 = 0.08 * (1.0 - ieee_math.exp(-hs / 3.0))
        g0_wind = _torsethaugen_g0(n_wind, m_wind)
        tp_wind = _power(
            (g0_wind * hs_wind * hs_wind) / (16.0 * s4 * _power(0.4, n_wind)), 1.0 / (n_wind - 1.0)
        )
        steepness = (2.0 * math.pi / GRAVITY) * hs / (tf * tf)
        gamma_wind = 1.0
        gamma_f = 35.0 * (1.0 + 3.5 * ieee_math.exp(-hs)) * _power(steepness, 0.857)
        gamma_swell = gamma_f * (1.0 + 6.0 * epsu)
    frequency_hz = omega[positive] / (2.0 * math.pi)
    wind = _torsethaugen_peak(frequency_hz, tp_wind, hs_wind, n_wind, m_wind, gamma_wind)
    swell = _torsethaugen_peak(frequency_hz, tp_swell, hs_swell, n_swell, m_swell, gamma_swell)
    spectrum[positive] = wind + swell
    return spectrum


# name -> (function, required parameters, optional parameters)
_SPECTRA: dict[str, tuple[Callable[..., np.ndarray], tuple[str, ...], tuple[str, ...]]] = {
    "jonswap": (jonswap_spectrum, ("hs", "w0", "gamma"), ()),
    "torsethaugen": (torsethaugen_spectrum, ("hs", "w0"), ()),
    "ittc": (ittc_spectrum, ("hs",), ("t0", "t1")),
}

#: The spectra :func:`wave_spectrum` knows, by name.
SPECTRUM_NAMES = tuple(_SPECTRA)


def wave_spectrum(name: str, omega: np.ndarray, **parameters: float) -> np.ndarray:
    """A wave spectrum S(ω) by name, with MSS's parameters by keyword.

    - ``"jonswap"``: ``hs`` (m), ``w0`` (rad/s), ``gamma`` (1–7, or 0 for DNV's formula);
    - ``"torsethaugen"``: ``hs`` (m), ``w0`` (rad/s);
    - ``"ittc"``: ``hs`` (m) and one of ``t0`` (modal period, s) or ``t1`` (mean period, s).

    Args:
        name: The spectrum's name.
        omega: Frequencies (rad/s, ≥ 0), any shape.
        **parameters: The spectrum's parameters.

    Returns:
        S(ω) (m² s), the shape of ``omega``.

    Raises:
        ValueError: An unknown name, a missing, unknown or out-of-range parameter.
    """
    if name not in _SPECTRA:
        raise ValueError(f"unknown wave spectrum {name!r}; known: {', '.join(SPECTRUM_NAMES)}")
    function, required, optional = _SPECTRA[name]
    missing = [key for key in required if key not in parameters]
    unknown = [key for key in parameters if key not in required + optional]
    if missing or unknown:
        expected = ", ".join(required + tuple(f"[{key}]" for key in optional))
        said = "; ".join(
            part
            for part in (
                f"missing {', '.join(missing)}" if missing else "",
                f"unknown {', '.join(unknown)}" if unknown else "",
            )
            if part
        )
        raise ValueError(f"wave spectrum {name!r} takes {expected}: {said}")
    for key, value in parameters.items():
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
        ):
            raise ValueError(
                f"wave spectrum {name!r}: {key} must be a finite number, got {value!r}"
            )
    if parameters["hs"] < 0.0:
        raise ValueError(f"wave spectrum {name!r}: hs must be ≥ 0 m, got {parameters['hs']!r}")
    for key in ("w0", "t0", "t1"):
        if key in parameters and not parameters[key] > 0.0:
            raise ValueError(f"wave spectrum {name!r}: {key} must be > 0, got {parameters[key]!r}")
    return function(omega, **{key: float(value) for key, value in parameters.items()})
