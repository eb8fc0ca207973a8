"""Wave spectra against Fossen's own MSS, and their energy against the significant height.

tests/data/wave_spectra_mss.csv is MSS's ``waveSpectrum.m`` run unchanged in Octave (see
tests/data/README.md). Every row must agree to 1e-12 relative; a zero there (an underflowed
exponential below the peak) must be a zero here.
"""

import csv
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import simpson

import usv_drake
from usv_drake import wave_spectrum
from usv_drake.model.wave_spectra import dnv_peakedness, gamma_function

DATA = Path(__file__).parent / "data" / "wave_spectra_mss.csv"


def _cases():
    cases = {}
    with DATA.open() as stream:
        for row in csv.DictReader(stream):
            cases.setdefault(row["case"], []).append(row)
    return cases


def _parameters(rows):
    kind = int(rows[0]["type"])
    p1, p2, p3 = (float(rows[0][key]) for key in ("p1", "p2", "p3"))
    if kind == 7:
        return "jonswap", {"hs": p1, "w0": p2, "gamma": p3}
    if kind == 8:
        return "torsethaugen", {"hs": p1, "w0": p2}
    if kind == 3:
        return "ittc", {"hs": p1, "t0": p2}
    raise AssertionError(f"unexpected MSS spectrum type {kind}")


CASES = _cases()


def test_the_file_holds_six_cases_of_eighty_rows():
    assert len(CASES) == 6
    assert all(len(rows) == 80 for rows in CASES.values())


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_row_equals_mss_to_1e_12(case):
    rows = CASES[case]
    name, parameters = _parameters(rows)
    omega = np.array([float(row["omega"]) for row in rows])
    expected = np.array([float(row["S"]) for row in rows])
    got = wave_spectrum(name, omega, **parameters)
    assert np.array_equal(got == 0.0, expected == 0.0)
    nonzero = expected != 0.0
    relative = np.abs(got[nonzero] - expected[nonzero]) / np.abs(expected[nonzero])
    assert relative.max() <= 1e-12


# The spectra's own normalisations are approximate, so 4 √m0 is not exactly Hs: DNV's
# JONSWAP factor 1 − 0.287 ln γ (DNV-RP-C205 gives it as an approximation) is off by about
# 0.1 %, the ITTC constants (487/1949 and 173/691 instead of exact ratios) by under 0.1 %,
# Torsethaugen's fitted parameters by about 2 %. m0 is integrated with Simpson's rule on
# 0–40 rad/s in 1e-4 rad/s steps; halving the steps changes it by < 1e-9 (checked below),
# so each bound is the formula's, not the grid's.
ENERGY_CASES = [
    ("jonswap", {"hs": 1.0, "w0": 0.9, "gamma": 3.3}, 0.002),
    ("jonswap", {"hs": 2.5, "w0": 0.7, "gamma": 3.3}, 0.002),
    ("jonswap", {"hs": 0.5, "w0": 1.4, "gamma": 2.0}, 0.002),
    ("jonswap", {"hs": 1.0, "w0": 1.5, "gamma": 0.0}, 0.002),
    ("ittc", {"hs": 1.0, "t0": 7.0}, 0.001),
    ("ittc", {"hs": 1.0, "t1": 6.0}, 0.001),
    ("torsethaugen", {"hs": 1.0, "w0": 0.9}, 0.025),
    ("torsethaugen", {"hs": 3.0, "w0": 0.6}, 0.025),
]


def _m0(name, parameters, steps):
    omega = np.linspace(0.0, 40.0, steps + 1)
    return simpson(wave_spectrum(name, omega, **parameters), x=omega)


@pytest.mark.parametrize(("name", "parameters", "bound"), ENERGY_CASES)
def test_four_root_m0_is_the_significant_height(name, parameters, bound):
    m0 = _m0(name, parameters, 400_000)
    assert abs(_m0(name, parameters, 200_000) - m0) <= 1e-9 * m0
    assert abs(4.0 * np.sqrt(m0) / parameters["hs"] - 1.0) <= bound


def test_dnv_peakedness_follows_its_three_branches():
    assert dnv_peakedness(1.0, 2.0) == 5.0  # k = π ≤ 3.6
    k = 2.0 * np.pi / (1.4 * 1.0)  # 4.49
    assert dnv_peakedness(1.0, 1.4) == pytest.approx(np.exp(5.75 - 1.15 * k), rel=1e-14)
    assert dnv_peakedness(1.0, 1.0) == 1.0  # k = 2π > 5


def test_gamma_function_matches_the_standard_library():
    import math

    for x in (0.25, 0.5, 0.6875, 0.75, 1.0, 1.5, 2.0, 3.3, 7.9, 12.0):
        assert gamma_function(x) == pytest.approx(math.gamma(x), rel=1e-14)


def test_is_exported_from_the_package():
    assert usv_drake.wave_spectrum is wave_spectrum
    assert "wave_spectrum" in usv_drake.__all__


def test_zero_frequency_is_zero_and_shape_is_kept():
    omega = np.array([[0.0, 0.5], [1.0, 2.0]])
    for name, parameters, _ in ENERGY_CASES:
        spectrum = wave_spectrum(name, omega, **parameters)
        assert spectrum.shape == (2, 2)
        assert spectrum[0, 0] == 0.0
        assert np.all(spectrum[1] > 0.0)


@pytest.mark.parametrize(
    ("name", "parameters", "message"),
    [
        ("pm", {"hs": 1.0}, "unknown wave spectrum 'pm'"),
        ("jonswap", {"hs": 1.0, "w0": 0.9}, "missing gamma"),
        ("jonswap", {"hs": 1.0, "w0": 0.9, "gamma": 3.3, "tp": 7}, "unknown tp"),
        ("jonswap", {"hs": 1.0, "w0": 0.9, "gamma": 9.0}, "gamma must be 0"),
        ("jonswap", {"hs": -1.0, "w0": 0.9, "gamma": 3.3}, "hs must be ≥ 0"),
        ("jonswap", {"hs": 1.0, "w0": 0.0, "gamma": 3.3}, "w0 must be > 0"),
        ("jonswap", {"hs": float("nan"), "w0": 0.9, "gamma": 3.3}, "finite number"),
        ("ittc", {"hs": 1.0}, "exactly one of t0 and t1"),
        ("ittc", {"hs": 1.0, "t0": 7.0, "t1": 6.0}, "exactly one of t0 and t1"),
        ("torsethaugen", {"hs": "1", "w0": 0.9}, "finite number"),
    ],
)
def test_wrong_names_and_parameters_are_refused_clearly(name, parameters, message):
    with pytest.raises(ValueError, match=message):
        wave_spectrum(name, np.array([0.5, 1.0]), **parameters)


def test_negative_frequencies_are_refused():
    with pytest.raises(ValueError, match="finite and ≥ 0"):
        wave_spectrum("ittc", np.array([-0.5, 1.0]), hs=1.0, t0=7.0)
