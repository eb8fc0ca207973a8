"""The obstacle sensor: what lies within a vessel's detection range."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from usv_drake.model import ieee_math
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
        float_loop = tracks is None and self.capacity <= FLOAT_LOOP_CANDIDATES
        self.state_port = self.DeclareVectorInputPort("state", STATE_SIZE)
        prerequisites = {self.state_port.ticket()}
        if tracks is not None:
            prerequisites.add(self.time_ticket())
        self.fleet_state_port = None
        if sees_vessels:
            self.fleet_state_port = self.DeclareVectorInputPort(
                "fleet_state", STATE_SIZE * fleet_size
            )
            prerequisites.add(self.fleet_state_port.ticket())
        # What the float loop reads, in one tuple (an attribute of a Drake system costs
        # twice a plain object's, and the loop runs per vessel per step). Each candidate
        # comes with the largest offset at which it may still be in range, with a margin
        # far above the rounding of hypot: one farther on one axis alone, or farther in
        # squared distance, is out of range without computing the hypot.
        vessel_reach = _reach(detection_range)
        obstacle_rows = []
        for x, y, r in self._obstacles.tolist():
            reach = _reach(detection_range + r)
            obstacle_rows.append((x, y, r, reach, reach * reach))
        self._float_loop_inputs = (
            self.state_port,
            self.fleet_state_port,
            (STATE_SIZE * self._others).tolist(),
            vessel_reach,
            vessel_reach * vessel_reach,
            obstacle_rows,
            detection_range,
        )
        self.obstacles_port = self.DeclareVectorOutputPort(
            "obstacles",
            1 + DETECTION_SIZE * self.capacity,
            self._calc_one_by_one if float_loop else self._calc_obstacles,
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
        candidates = self.candidates(context)
        surface = ieee_math.hypot_array(candidates[:, 0] - x, candidates[:, 1] - y) - self._radii
        inside = surface <= self._range
        count = np.count_nonzero(inside)
        if not count:  # the usual case: nothing within range
            output.set_value(self._nothing)
            return
        reading = np.zeros(1 + DETECTION_SIZE * self.capacity)
        reading[0] = count
        reading[1 : 1 + DETECTION_SIZE * count] = candidates[inside].ravel()
        output.set_value(reading)

    def _calc_one_by_one(self, context, output) -> None:
        """:meth:`_calc_obstacles` for few fixed candidates: the same test in Python floats.

        ``ieee_math.hypot`` gives the bits of ``hypot_array``, so the same candidates are
        found, and they are written in the same order (other vessels, then the obstacles).
        ``hypot - 0.0`` of a vessel (radius 0) is the hypot itself, so it is not subtracted.
        """
        (
            state_port,
            fleet_state_port,
            others_x_index,
            vessel_reach,
            vessel_reach_squared,
            obstacle_rows,
            detection_range,
        ) = self._float_loop_inputs
        state = state_port.EvalBasicVector(context)
        x, y = state[0], state[1]
        found = []
        if others_x_index:
            fleet = fleet_state_port.EvalBasicVector(context)
            for index in others_x_index:
                other_x = fleet[index]
                dx = other_x - x
                if dx > vessel_reach or dx < -vessel_reach:
                    continue
                other_y = fleet[index + 1]
                dy = other_y - y
                if dx * dx + dy * dy > vessel_reach_squared:
                    continue
                if ieee_math.hypot(dx, dy) <= detection_range:
                    found += (other_x, other_y, 0.0)
        for obstacle_x, obstacle_y, radius, reach, reach_squared in obstacle_rows:
            dx = obstacle_x - x
            if dx > reach or dx < -reach:
                continue
            dy = obstacle_y - y
            if dx * dx + dy * dy > reach_squared:
                continue
            if ieee_math.hypot(dx, dy) - radius <= detection_range:
                found += (obstacle_x, obstacle_y, radius)
        output.SetZero()
        if not found:
            return
        output.SetAtIndex(0, float(len(found) // DETECTION_SIZE))
        for index, value in enumerate(found, 1):
            output.SetAtIndex(index, value)
