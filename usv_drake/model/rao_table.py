"""A vessel's wave-force RAOs and mean-drift coefficients, as a table over frequency and direction.

The Otter's table ships as ``usv_drake/data/otter_wave_raos.csv``, computed once by
``tools/otter_wave_raos.py`` with Capytaine on MSS-Capytaine's Otter hull (its provenance is
in the file's header and ``usv_drake/data/README.md``). Frames: the body frame (x forward,
y to port, yaw counter-clockwise), moments about the body origin; ``direction`` is the
direction the waves travel toward relative to the bow (0 following seas, π head seas), on
a uniform grid from 0 to 2π inclusive.

A force RAO H (per metre of wave amplitude) acts in MSS's form: a component of elevation
a cos θ at the body origin gives τ = |H| a cos(θ + ∠H) = a (Re H cos θ − Im H sin θ). The
mean drift D (per squared amplitude) gives τ̄ = a² D.
"""

import csv
import functools
import importlib.resources
from dataclasses import dataclass

import numpy as np

#: The degrees of freedom the 3-DOF plants take, in the table's columns.
PLANE_DOFS = ("surge", "sway", "yaw")
#: Every degree of freedom of the table.
TABLE_DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")


@dataclass(frozen=True)
class RaoTable:
    """Force RAOs and mean drift on a (frequency, direction) grid.

    Attributes:
        frequency: Wave frequencies ω (rad/s), increasing, shape ``(F,)``.
        direction: Relative directions (rad), uniform from 0 to 2π inclusive, shape ``(D,)``.
        force: Complex force RAOs H (N/m, N m/m), shape ``(F, D, 6)`` in :data:`TABLE_DOFS`.
        drift: Mean-drift coefficients (N/m², N m/m²), shape ``(F, D, 3)`` in :data:`PLANE_DOFS`.
        source: Where the table came from (its file's header).
    """

    frequency: np.ndarray
    direction: np.ndarray
    force: np.ndarray
    drift: np.ndarray
    source: str = ""


def read_rao_table(lines) -> RaoTable:
    """A table from CSV text lines (``#`` lines are its provenance).

    Args:
        lines: The file's lines.

    Returns:
        The table.
    """
    lines = list(lines)
    source = " ".join(line[1:].strip() for line in lines if line.startswith("#"))
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    frequency = np.unique([float(row["omega"]) for row in rows])
    written = np.unique([float(row["direction"]) for row in rows])
    # The grid is uniform over [0, 2π]; the file rounds it to 10 digits, so rebuild it.
    direction = np.arange(written.size) * (2.0 * np.pi / (written.size - 1))
    if not np.allclose(written, direction, rtol=0.0, atol=1e-8):
        raise ValueError("an RAO table's directions must be uniform from 0 to 2π inclusive")
    shape = (frequency.size, direction.size)
    force = np.zeros(shape + (len(TABLE_DOFS),), dtype=complex)
    drift = np.zeros(shape + (len(PLANE_DOFS),))
    for row in rows:
        i = int(np.searchsorted(frequency, float(row["omega"])))
        j = int(np.searchsorted(written, float(row["direction"])))
        for k, dof in enumerate(TABLE_DOFS):
            force[i, j, k] = complex(float(row[f"{dof}_re"]), float(row[f"{dof}_im"]))
        for k, dof in enumerate(PLANE_DOFS):
            drift[i, j, k] = float(row[f"drift_{dof}"])
    return RaoTable(frequency, direction, force, drift, source)


@functools.cache
def otter_rao_table() -> RaoTable:
    """The Otter's table, shipped with the package (read once)."""
    text = importlib.resources.files("usv_drake").joinpath("data/otter_wave_raos.csv")
    return read_rao_table(text.read_text().splitlines())


@dataclass(frozen=True)
class ComponentRaos:
    """A table interpolated in frequency at a sea's K component frequencies (done once).

    Attributes:
        direction_step: The table's direction spacing (rad).
        values: Per component and table direction, shape ``(K, D, 9)``: Re H and Im H of
            surge, sway and yaw, then the three drift coefficients.
        channels: The same numbers channel first, ``(9, K·D)``, entry ``k·D + j`` (for
            fast look-ups).
    """

    direction_step: float
    values: np.ndarray
    channels: np.ndarray


def interpolate_in_frequency(table: RaoTable, frequency: np.ndarray) -> ComponentRaos:
    """The table at the given frequencies, linearly on real and imaginary parts (as MSS does).

    Below the table's first frequency the loads fall linearly to 0 at ω = 0 (the horizontal
    first-order loads vanish as k = ω²/g does, and so does the drift); above its last they are
    held at the last row's values.

    Args:
        table: The vessel's table.
        frequency: The components' frequencies (rad/s), shape ``(K,)``.

    Returns:
        The interpolated values.
    """
    columns = [TABLE_DOFS.index(dof) for dof in PLANE_DOFS]
    grid = np.concatenate(
        [table.force[:, :, columns].real, table.force[:, :, columns].imag, table.drift], axis=2
    )
    grid = np.concatenate([np.zeros((1,) + grid.shape[1:]), grid])
    nodes = np.concatenate([[0.0], table.frequency])
    clipped = np.minimum(np.asarray(frequency, dtype=float), nodes[-1])
    index = np.minimum(np.searchsorted(nodes, clipped, side="right") - 1, nodes.size - 2)
    weight = (clipped - nodes[index]) / (nodes[index + 1] - nodes[index])
    w = weight[:, None, None]
    values = (1.0 - w) * grid[index] + w * grid[index + 1]
    step = float(table.direction[1] - table.direction[0])
    channels = np.ascontiguousarray(values.reshape(-1, values.shape[2]).T)
    return ComponentRaos(direction_step=step, values=values, channels=channels)
