"""The obstacle sensor: what lies within a vessel's detection range."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from usv_drake.model import float_ops
from usv_drake.model.moving_obstacles import ObstacleTracks, obstacle_positions
from usv_drake.systems.plant import STATE_SIZE
from usv_drake.systems.ports import input_view

#: Values per detection in the sensor's output: ``x, y, radius``.
DETECTION_SIZE = 3

#: Up to this many candidates a sensor tests them one by one in Python floats; beyond it,
#: one NumPy expression over all of them costs less than the loop.
FLOAT_LOOP_CANDIDATES = 24


def _reach(distance: float) -> float:
    """A bound above ``distance`` by far more than the rounding of a hypot and a subtraction."""
    return distance * (1.0 + 1e-9) + 1e-9


def unpack_detections(reading: np.ndarray) -> np.ndarray:
    """Turns a sensor output into rows ``(x, y, radius)``, one per detection.

    Args:
        reading: The ``obstacles`` output: ``[count, x₁, y₁, r₁, x₂, …]`` padded with zeros.

    Returns:
        The detections, shape ``(count, 3)``, in the sensor's order.
    """
    count = int(reading[0])
    return reading[1 : 1 + DETECTION_SIZE * count].reshape(count, DETECTION_SIZE)


class ObstacleSensor(LeafSystem):
    """Reports the obstacles (and, optionally, the other vessels) within detection range.

    An obstacle is detected when the distance from the vessel to its surface is at most
    ``detection_range``; a moving obstacle is where its track puts it at the context's
    time. Other vessels are reported as points (radius 0) before the fixed
    obstacles, in fleet order, which is the order in which the reference program sums them.

    Ports:
        state (input, 5): this vessel's state.
        fleet_state (input, 5N): every vessel's state (only when ``sees_vessels``).
        obstacles (output, 1 + 3·capacity): ``[count, x₁, y₁, r₁, …]``, zero-padded; the
            capacity is every obstacle plus every other vessel, so nothing is ever dropped.

    Args:
        obstacles: Fixed obstacles as rows ``(x, y, radius)``.
        detection_range: ``R`` (m).
        own_index: This vessel's index in the fleet.
        fleet_size: ``N``.
        sees_vessels: Report the other vessels too.
        tracks: The obstacles' tracks, when some move (their rows are then the positions
            at ``t = 0``); ``None``: every obstacle is fixed.
    """

    def __init__(
        self,
        obstacles: np.ndarray,
        detection_range: float,
        own_index: int,
        fleet_size: int,
        sees_vessels: bool,
        tracks: ObstacleTracks | None = None,
    ):
        super().__init__()
        self._tracks = tracks
        self._obstacles = np.asarray(obstacles, dtype=float).reshape(-1, 3)
        self._range = detection_range
        self._own_index = own_index
        self._sees_vessels = sees_vessels
        others = [i for i in range(fleet_size) if i != own_index] if sees_vessels else []
        self._others = np.array(others, dtype=int)
        self.capacity = len(self._obstacles) + len(others)
        # Rows of other vessels (radius 0, positions filled per evaluation), then obstacles.
        self._candidates_buffer = np.vstack([np.zeros((len(others), 3)), self._obstacles])
        # Where the other vessels' x, y sit in the flat fleet state, and the view of the
        # buffer they fill: one gather per evaluation instead of a reshape and a 2-D index.
        self._others_xy_index = (STATE_SIZE * self._others[:, None] + np.arange(2)).reshape(-1, 2)
        self._others_xy = self._candidates_buffer[: len(others), :2]
        self._radii = self._candidates_buffer[:, 2].copy()
        self._nothing = np.zeros(1 + DETECTION_SIZE * self.capacity)
        # The float loop reads the fixed rows kept below; moving rows take the array path.
        self._float_loop = tracks is None and self.capacity <= FLOAT_LOOP_CANDIDATES
        self._others_x_index = (STATE_SIZE * self._others).tolist()
        # Each obstacle with the largest axis offset at which it may still be in range,
        # with a margin far above the rounding of hypot: one farther on one axis alone is
        # out of range without the test (hypot is at least either offset).
        self._far = _reach(detection_range)
        self._obstacle_rows = [
            ((x, y, r), _reach(detection_range + r)) for x, y, r in self._obstacles.tolist()
        ]
        self.state_port = self.DeclareVectorInputPort("state", STATE_SIZE)
        prerequisites = {self.state_port.ticket()}
        if tracks is not None:
            prerequisites.add(self.time_ticket())
        if sees_vessels:
            self.fleet_state_port = self.DeclareVectorInputPort(
                "fleet_state", STATE_SIZE * fleet_size
            )
            prerequisites.add(self.fleet_state_port.ticket())
        self.obstacles_port = self.DeclareVectorOutputPort(
            "obstacles",
            1 + DETECTION_SIZE * self.capacity,
            self._calc_obstacles,
            prerequisites_of_calc=prerequisites,
        )

    def candidates(self, context) -> np.ndarray:
        """Everything this sensor could report, as rows ``(x, y, radius)``, in order."""
        if self._tracks is not None:
            # Scratch buffers, refilled on every evaluation: the result depends only on the
            # context, and Drake copies the output value it is given.
            here = obstacle_positions(self._tracks, context.get_time())
            self._candidates_buffer[len(self._others) :, :2] = here
        if not self._sees_vessels:
            return self._candidates_buffer if self._tracks is not None else self._obstacles
        self._others_xy[...] = input_view(self.fleet_state_port, context)[self._others_xy_index]
        return self._candidates_buffer

    def _calc_obstacles(self, context, output) -> None:
        state = self.state_port.EvalBasicVector(context)  # two scalars: no array needed
        x, y = state[0], state[1]
        if self._float_loop:
            self._calc_one_by_one(context, x, y, output)
            return
        candidates = self.candidates(context)
        surface = np.hypot(candidates[:, 0] - x, candidates[:, 1] - y) - self._radii
        inside = surface <= self._range
        count = np.count_nonzero(inside)
        if not count:  # the usual case: nothing within range
            output.set_value(self._nothing)
            return
        reading = np.zeros(1 + DETECTION_SIZE * self.capacity)
        reading[0] = count
        reading[1 : 1 + DETECTION_SIZE * count] = candidates[inside].ravel()
        output.set_value(reading)

    def _calc_one_by_one(self, context, x: float, y: float, output) -> None:
        """:meth:`_calc_obstacles` for few candidates: the same test in Python floats.

        ``float_ops.hypot`` is NumPy's ``hypot``, so the same candidates are found, and they
        are written in the same order (other vessels, then the obstacles).
        """
        detection_range = self._range
        found = []
        if self._sees_vessels:
            far = self._far
            fleet = self.fleet_state_port.EvalBasicVector(context)
            for index in self._others_x_index:
                dx = fleet[index] - x
                if dx > far or dx < -far:
                    continue
                dy = fleet[index + 1] - y
                if float_ops.hypot(dx, dy) - 0.0 <= detection_range:
                    found.append((fleet[index], fleet[index + 1], 0.0))
        for obstacle, far in self._obstacle_rows:
            dx = obstacle[0] - x
            if dx > far or dx < -far:
                continue
            if float_ops.hypot(dx, obstacle[1] - y) - obstacle[2] <= detection_range:
                found.append(obstacle)
        output.SetZero()
        if not found:
            return
        output.SetAtIndex(0, float(len(found)))
        index = 1
        for row in found:
            for value in row:
                output.SetAtIndex(index, value)
                index += 1
