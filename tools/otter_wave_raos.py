"""Compute the Otter's wave-force RAOs and mean-drift coefficients with Capytaine (run once).

Usage (from the repository root, with ``capytaine==3.0.0`` installed in the venv; it is not a
dependency of usv_drake)::

    .venv/bin/python tools/otter_wave_raos.py [--out usv_drake/data/otter_wave_raos.csv]

The hull is MSS-Capytaine's approximate Otter at 55 kg (cybergalactic/MSS-Capytaine,
``vessels_capytaine/otter_55kg_csv/``, commit 4909a30, MIT licence): one demi-hull's offsets
(``tools/data/otter_55kg_offset_points.csv``, copied unchanged), two demi-hulls 0.79 m apart,
mass 55 kg with its centre of gravity at x = 0.201 m, 0.199 m above the waterline, and its
gyration radii (``config.json``). The mesh here is built from those offsets by this script
(each section resampled by arc length, stations resampled along x, both sides, the ends
closed) and is coarser than MSS-Capytaine's 12 × 48, so the solve takes minutes on one core.

What it writes, one row per (frequency, direction), in the project's body frame (x forward,
y to port, z up; yaw counter-clockwise) with moments about the body origin (midships on the
waterline, where the plant's position is):

- ``omega`` (rad/s) and ``direction`` (rad): the wave frequency and the direction the waves
  travel toward relative to the bow (0: following seas, π: head seas, π/2: from starboard);
- ``<dof>_re``, ``<dof>_im`` for surge, sway, heave, roll, pitch, yaw: the first-order force
  RAO H per metre of wave amplitude (N/m, N m/m), in MSS's form τ = |H| a cos(θ + ∠H) for a
  component of elevation a cos θ at the body origin (Capytaine's complex amplitudes use the
  e^(−iωt) convention, so H is their complex conjugate);
- ``drift_surge``, ``drift_sway``, ``drift_yaw``: Capytaine's far-field (Kochin) mean drift
  per squared wave amplitude (N/m², N m/m²), with the motions from potential damping only,
  as MSS-Capytaine computes it.

It prints the mesh's hydrostatics next to MSS-Capytaine's ``hydrostatics.json``.
"""

import argparse
import csv
import datetime
import logging
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OFFSETS = ROOT / "tools" / "data" / "otter_55kg_offset_points.csv"
DEFAULT_OUT = ROOT / "usv_drake" / "data" / "otter_wave_raos.csv"

RHO, G = 1025.0, 9.81
MASS = 55.0
# config.json, converted from MSS's FSD (x forward, y starboard, z down) to z up.
CENTRE_OF_GRAVITY = np.array([0.201, 0.0, 0.199])
GYRATION = {"R44": 0.432, "R55": 0.5, "R66": 0.5, "R46": -0.0179}
HULL_SPACING = 0.79
# hydrostatics.json of the same case, for the check printed at the end.
REFERENCE = {
    "displaced_mass_kg": 55.00000000492275,
    "waterplane_area_m2": 0.681372442846427,
    "GM_T_m": 1.77839982231667,
}

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
# A coarser grid than MSS-Capytaine's 76 frequencies over 0.2–9.5 rad/s: a small USV's
# seas peak between about 1 and 4 rad/s, and the RAOs are interpolated between rows.
FREQUENCIES = np.array(
    [
        0.2,
        0.4,
        0.6,
        0.8,
        1.0,
        1.2,
        1.4,
        1.6,
        1.8,
        2.0,
        2.25,
        2.5,
        2.75,
        3.0,
        3.25,
        3.5,
        3.75,
        4.0,
        4.5,
        5.0,
        5.5,
        6.0,
        6.5,
        7.0,
        8.0,
        9.0,
    ]
)
DIRECTION_STEP_DEGREES = 15.0


def read_sections(path: Path) -> list[tuple[float, np.ndarray]]:
    """Stations of the offset table: ``x`` and rows ``(half_breadth, depth)`` keel → waterline."""
    stations: dict[float, list[tuple[float, float]]] = {}
    with path.open() as stream:
        for row in csv.DictReader(stream):
            x = float(row["x_m"])
            stations.setdefault(x, []).append((float(row["half_breadth_m"]), float(row["z_m"])))
    return [(x, np.array(stations[x])) for x in sorted(stations)]


def resample_section(profile: np.ndarray, count: int) -> np.ndarray:
    """``count`` points along a section, equally spaced in arc length from keel to waterline."""
    steps = np.linalg.norm(np.diff(profile, axis=0), axis=1)
    along = np.concatenate([[0.0], np.cumsum(steps)])
    target = np.linspace(0.0, along[-1], count)
    return np.column_stack([np.interp(target, along, profile[:, i]) for i in range(2)])


def demihull_faces(sections, points_per_section: int, stations: int) -> list[np.ndarray]:
    """The wetted surface of one demi-hull about its own centreline, as quadrilaterals (z up)."""
    xs = np.array([x for x, _ in sections])
    profiles = np.array([resample_section(p, points_per_section) for _, p in sections])
    new_xs = np.linspace(xs[0], xs[-1], stations)
    grid = np.empty((stations, points_per_section, 2))
    for j in range(points_per_section):
        for k in range(2):
            grid[:, j, k] = np.interp(new_xs, xs, profiles[:, j, k])
    faces = []

    def point(i, j, side):
        return np.array([new_xs[i], side * grid[i, j, 0], -grid[i, j, 1]])

    for i in range(stations - 1):
        for j in range(points_per_section - 1):
            for side in (1.0, -1.0):
                quad = [
                    point(i, j, side),
                    point(i + 1, j, side),
                    point(i + 1, j + 1, side),
                    point(i, j + 1, side),
                ]
                faces.append(np.array(quad if side < 0 else quad[::-1]))
    for i, sign in ((0, -1.0), (stations - 1, 1.0)):  # transom and bow: close the ends
        for j in range(points_per_section - 1):
            quad = [
                point(i, j, 1.0),
                point(i, j + 1, 1.0),
                point(i, j + 1, -1.0),
                point(i, j, -1.0),
            ]
            faces.append(np.array(quad if sign > 0 else quad[::-1]))
    return faces


def hull_faces(points_per_section: int = 8, stations: int = 24) -> np.ndarray:
    """Both demi-hulls' wetted quadrilaterals, shape ``(faces, 4, 3)`` (z up, normals out)."""
    sections = read_sections(OFFSETS)
    faces = []
    for centre in (-HULL_SPACING / 2.0, HULL_SPACING / 2.0):
        for face in demihull_faces(sections, points_per_section, stations):
            faces.append(face + np.array([0.0, centre, 0.0]))
    return np.array(faces)


def build_body(points_per_section: int, stations: int):
    """Both demi-hulls as one Capytaine floating body with six rigid dofs about the CG."""
    import capytaine as cpt  # noqa: PLC0415 (the tests import this file without capytaine)

    vertices = hull_faces(points_per_section, stations).reshape(-1, 3)
    indices = np.arange(vertices.shape[0]).reshape(-1, 4)
    mesh = cpt.Mesh(vertices, indices, name="otter_55kg")
    lid = mesh.generate_lid(z=-0.01)  # against irregular frequencies
    body = cpt.FloatingBody(
        mesh=mesh,
        lid_mesh=lid,
        dofs=cpt.rigid_body_dofs(rotation_center=CENTRE_OF_GRAVITY),
        center_of_mass=CENTRE_OF_GRAVITY,
        mass=MASS,
        name="otter_55kg",
    )
    inertia = np.zeros((6, 6))
    inertia[0:3, 0:3] = MASS * np.eye(3)
    r44, r55, r66, r46 = (GYRATION[k] for k in ("R44", "R55", "R66", "R46"))
    inertia[3, 3], inertia[4, 4], inertia[5, 5] = (
        MASS * r44 * r44,
        MASS * r55 * r55,
        MASS * r66 * r66,
    )
    # FSD → z up flips the sign of the roll–yaw product (y and z both change sign).
    inertia[3, 5] = inertia[5, 3] = -MASS * r46 * abs(r46)
    body.inertia_matrix = body.add_dofs_labels_to_matrix(inertia)
    body.hydrostatic_stiffness = body.compute_hydrostatic_stiffness(rho=RHO, g=G)
    return body


def hydrostatics(body) -> dict[str, float]:
    """Displaced mass, waterplane area and transverse metacentric height of the mesh."""
    return {
        "displaced_mass_kg": float(body.disp_mass(rho=RHO)),
        "waterplane_area_m2": float(body.waterplane_area),
        "GM_T_m": float(body.transversal_metacentric_height),
    }


def solve(body, frequencies: np.ndarray, directions: np.ndarray):
    """Excitation forces and far-field mean drift for every frequency and direction."""
    import capytaine as cpt  # noqa: PLC0415 (the tests import this file without capytaine)
    import xarray as xr  # noqa: PLC0415
    from capytaine.post_pro.mean_drift_force import (  # noqa: PLC0415
        far_field_mean_drift_force,
    )

    step = 2.0 * np.pi / 180.0  # Kochin functions every 2°, past both ends for the derivative
    theta = np.arange(-1, 182) * step
    test_matrix = xr.Dataset(
        coords={
            "omega": frequencies,
            "wave_direction": directions,
            "radiating_dof": list(body.dofs),
            "water_depth": [np.inf],
            "rho": [RHO],
            "g": [G],
            "theta": theta,
        }
    )
    dataset = cpt.BEMSolver().fill_dataset(test_matrix, body)
    motion = cpt.post_pro.rao(dataset)
    excitation = dataset["excitation_force"]  # Froude–Krylov + diffraction, e^(−iωt)
    drift = np.empty((frequencies.size, directions.size, 3))
    for index in range(directions.size):
        selection = {"wave_direction": slice(index, index + 1)}
        result = far_field_mean_drift_force(motion.isel(**selection), dataset.isel(**selection))
        for k, key in enumerate(("drift_force_surge", "drift_force_sway", "drift_force_yaw")):
            values = result[key].transpose("omega", "wave_direction_k", "wave_direction_l")
            drift[:, index, k] = np.real(values.values[:, 0, 0])
    forces = excitation.transpose("omega", "wave_direction", "influenced_dof").values
    return forces, drift


def main() -> int:
    """Builds the mesh, checks its hydrostatics, solves, and writes the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--points-per-section", type=int, default=8)
    parser.add_argument("--stations", type=int, default=24)
    args = parser.parse_args()
    logging.getLogger("capytaine").setLevel(logging.WARNING)
    import capytaine  # noqa: PLC0415

    body = build_body(args.points_per_section, args.stations)
    checks = hydrostatics(body)
    for key, value in checks.items():
        print(
            f"{key}: {value:.6g} (MSS-Capytaine {REFERENCE[key]:.6g}, "
            f"{100.0 * (value / REFERENCE[key] - 1.0):+.2f} %)"
        )
    print(f"panels: {body.mesh.nb_faces} hull, {body.lid_mesh.nb_faces} lid")
    # Directions 0..π only: the hull is symmetric port–starboard, so the other half mirrors.
    half = np.deg2rad(np.arange(0.0, 180.0 + 1e-9, DIRECTION_STEP_DEGREES))
    forces, drift = solve(body, FREQUENCIES, half)
    # Moments about the body origin: M_O = M_G + r_G × F (first order; Capytaine's far-field
    # drift yaw moment is about the origin already).
    x_g, z_g = CENTRE_OF_GRAVITY[0], CENTRE_OF_GRAVITY[2]
    moment = forces.copy()
    moment[..., 3] = forces[..., 3] - z_g * forces[..., 1]  # roll: y_G F_z − z_G F_y
    moment[..., 4] = forces[..., 4] + z_g * forces[..., 0] - x_g * forces[..., 2]
    moment[..., 5] = forces[..., 5] + x_g * forces[..., 1]
    rao = np.conj(moment)  # MSS's form: τ = |H| a cos(θ + ∠H)
    # Mirror to π..2π: direction β ↦ 2π − β flips y: sway, roll and yaw change sign.
    mirror_sign = np.array([1, -1, 1, -1, 1, -1])
    drift_sign = np.array([1, -1, -1])
    rows = []
    full = np.deg2rad(np.arange(0.0, 360.0 + 1e-9, DIRECTION_STEP_DEGREES))
    for i, omega in enumerate(FREQUENCIES):
        for beta in full:
            degrees = np.rad2deg(beta)
            if degrees <= 180.0 + 1e-9:
                j = int(round(degrees / DIRECTION_STEP_DEGREES))
                values, drifts = rao[i, j], drift[i, j]
            else:
                j = int(round((360.0 - degrees) / DIRECTION_STEP_DEGREES))
                values, drifts = rao[i, j] * mirror_sign, drift[i, j] * drift_sign
            rows.append(
                [omega, beta, *np.column_stack([values.real, values.imag]).ravel(), *drifts]
            )
    header = ["omega", "direction"]
    header += [f"{dof}_{part}" for dof in DOFS for part in ("re", "im")]
    header += ["drift_surge", "drift_sway", "drift_yaw"]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with args.out.open("w", newline="") as stream:
        stream.write(
            f"# Otter (MSS-Capytaine otter_55kg_csv hull) wave RAOs, capytaine "
            f"{capytaine.__version__}, tools/otter_wave_raos.py, "
            f"{datetime.date.today().isoformat()}\n"
        )
        stream.write(
            f"# mesh: {args.points_per_section} points per section, {args.stations} "
            f"stations; " + "; ".join(f"{k} {v:.6g}" for k, v in checks.items()) + "\n"
        )
        writer = csv.writer(stream, lineterminator="\n")
        writer.writerow(header)
        for row in rows:
            writer.writerow([f"{value:.10g}" for value in row])
    print(f"wrote {args.out} ({len(rows)} rows)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
