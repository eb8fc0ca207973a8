"""The safety filter's QP for one vessel, solved by Drake's ``MathematicalProgram``.

The per-vessel counterpart of :func:`usv_drake.model.halfplanes.project`: the same problem,
``min ‖u − u_nom‖²`` subject to ``normals · u ≥ offsets`` and the box of ``confine``,
handed to a QP solver that pydrake ships (Clarabel by default, or OSQP). Tolerances are
set tight enough that both agree with the exact projection to well within 1e-9 m/s. OSQP
polishes its solution on the active set, which makes it exact up to rounding when it
converges, but on degenerate vertices (two rows and the box meeting at the optimum) it can
stop at its iteration limit; that is reported as an unsolved QP, like an infeasible one.
Clarabel, an interior-point method, has no such failure here, hence the default.
"""

import numpy as np
from pydrake.solvers import (
    ClarabelSolver,
    MathematicalProgram,
    OsqpSolver,
    SolverOptions,
)

from usv_drake.model import ieee_math
from usv_drake.model.halfplanes import Projection
from usv_drake.model.small_matrices import dot2

#: The solvers this module can use, by the name a scenario would give.
SOLVERS = ("clarabel", "osqp")


def _options(solver_name: str) -> tuple[object, SolverOptions]:
    options = SolverOptions()
    if solver_name == "osqp":
        solver = OsqpSolver()
        for key, value in (("eps_abs", 1e-12), ("eps_rel", 1e-12)):
            options.SetOption(solver.solver_id(), key, value)
        for key, value in (("polishing", 1), ("max_iter", 100000)):
            options.SetOption(solver.solver_id(), key, value)
        return solver, options
    if solver_name == "clarabel":
        solver = ClarabelSolver()
        for key in ("tol_gap_abs", "tol_gap_rel", "tol_feas", "tol_ktratio"):
            options.SetOption(solver.solver_id(), key, 1e-12)
        return solver, options
    raise ValueError(f"unknown QP solver {solver_name!r}; expected one of {', '.join(SOLVERS)}")


def solve_safety_qp(
    nominal: np.ndarray,
    normals: np.ndarray,
    offsets: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    solver_name: str = "clarabel",
) -> Projection:
    """The velocity closest to ``nominal`` that satisfies every row and the box.

    Args:
        nominal: The controller's command ``u_nom``, shape ``(2,)``.
        normals: Row normals, shape ``(K, 2)``.
        offsets: Row offsets, shape ``(K,)``: the rows are ``normals · u ≥ offsets``.
        lower: The box's lower corner, shape ``(2,)``.
        upper: The box's upper corner, shape ``(2,)``.
        solver_name: ``clarabel`` or ``osqp``.

    Returns:
        The solution and whether the solver solved the QP; where not (infeasible, or OSQP
        out of iterations), ``nominal`` and False, never an exception or a NaN: the caller
        applies its fallback.
    """
    nominal = np.asarray(nominal, dtype=float)
    solver, options = _options(solver_name)
    program = MathematicalProgram()
    u = program.NewContinuousVariables(2, "u")
    program.AddQuadraticCost(2.0 * np.eye(2), -2.0 * nominal, float(dot2(nominal, nominal)), u)
    program.AddBoundingBoxConstraint(np.asarray(lower, float), np.asarray(upper, float), u)
    normals = np.asarray(normals, dtype=float).reshape(-1, 2)
    offsets = np.asarray(offsets, dtype=float).reshape(-1)
    length = ieee_math.hypot_array(normals[:, 0], normals[:, 1])
    constant = length == 0.0
    if np.any(constant & (offsets > 0.0)):
        return Projection(nominal.copy(), np.bool_(False))
    if np.any(~constant):
        # Unit normals: the barrier rows' normals are 2d, metres long, and Clarabel can stall
        # at its iteration limit on feasible problems whose rows differ that much in scale.
        scale = length[~constant]
        program.AddLinearConstraint(
            normals[~constant] / scale[:, None],
            offsets[~constant] / scale,
            np.full(int((~constant).sum()), np.inf),
            u,
        )
    result = solver.Solve(program, None, options)
    solution = result.GetSolution(u) if result.is_success() else None
    if solution is None or not np.all(np.isfinite(solution)):
        return Projection(nominal.copy(), np.bool_(False))
    return Projection(np.asarray(solution, dtype=float), np.bool_(True))
