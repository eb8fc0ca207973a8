"""Draws a fleet in Meshcat: hulls, obstacles, goal, communication edges and trails.

The visualiser is a sink: it reads the fleet's stacked state and publishes to Meshcat every
control period. It never changes the simulation, so a run with it is bit-identical to a run
without it. While Meshcat records (``StartRecording``), every transform and property is
also saved into the animation at the state's time, so ``PublishRecording`` and
``StaticHtml`` give a replay that plays offline.
"""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, MeshcatCone, Rgba, Sphere
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.framework import EventStatus, LeafSystem

from usv_drake.model.moving_obstacles import ObstacleTracks, obstacle_positions
from usv_drake.palette import EDGE_COLOR, GOAL_COLOR, OBSTACLE_COLOR, rgb, vessel_colors
from usv_drake.systems.plant import STATE_SIZE
from usv_drake.systems.view_guides import (
    GRID_COLOR,
    LegendEntry,
    grid_over,
    legend_entries,
    overlay_html,
    with_overlay,
)

#: Root of everything the visualiser draws in the Meshcat scene tree.
ROOT = "/usv_drake"

#: A point obstacle (radius 0) is drawn with this radius so it can be seen (m).
POINT_OBSTACLE_RADIUS = 0.08

# Heights (m) that keep flat things stacked in a fixed order when seen from above.
_GRID_Z, _DISC_Z, _TRAIL_Z, _EDGE_Z, _HULL_Z = -0.02, 0.0, 0.01, 0.12, 0.05


@dataclass
class VisualizerOptions:
    """How the fleet is drawn.

    Attributes:
        top_down: Orthographic top-down view (Meshcat's 2D render mode); ``False`` keeps
            Meshcat's 3D perspective camera.
        detection_discs: Draw each vessel's detection range as a faint disc around it.
        trails: Draw the path each vessel has sailed.
        trail_chunk_steps: Trails are drawn in pieces of this many steps; in a replay a
            piece appears once the vessel has sailed it, so a trail lags the hull by at
            most this many steps.
        grid: Draw a metre grid at a round spacing under the scene
            (``usv_drake.systems.view_guides``).
    """

    top_down: bool = True
    detection_discs: bool = True
    trails: bool = True
    trail_chunk_steps: int = 5
    grid: bool = True


@dataclass
class SceneSpec:
    """What there is to draw, in plain numbers (built from a scenario by ``fleet.py``).

    Attributes:
        names: Vessel names, in fleet order.
        leader: Index of the leader.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``.
        goal: The leader's goal ``(x, y)``.
        goal_tolerance: Arrival radius around the goal (m).
        hull_radius: Radius of a vessel's hull (m); the drawn hull is this long each way.
        detection_range: Radius of the detection disc (m).
        edges: Communication links as ``(sender index, receiver index)``.
        communication_range: Links longer than this deliver nothing and are hidden; ``None``
            is unlimited.
        initial_positions: Start positions, shape ``(N, 2)`` (frame the top-down view).
        time_step: Control period (s): the publishing period.
        influence_range: Range of the obstacles' repulsion beyond their surface (m), drawn
            as a faint disc around each; ``None`` draws none.
        tracks: The obstacles' tracks when some move (``obstacles`` are then their rows at
            ``t = 0``, and the moving ones are drawn where they are at each step).
    """

    names: list[str]
    leader: int
    obstacles: np.ndarray
    goal: np.ndarray
    goal_tolerance: float
    hull_radius: float
    detection_range: float
    edges: list[tuple[int, int]]
    communication_range: float | None
    initial_positions: np.ndarray
    time_step: float
    influence_range: float | None = None
    tracks: ObstacleTracks | None = None


def hull_outline(hull_radius: float) -> np.ndarray:
    """The hull's outline in its body frame (``x`` forward): a pointed bow, a square stern.

    Args:
        hull_radius: The hull's radius (m): the outline is ``2 r`` long and ``0.9 r`` wide.

    Returns:
        Corners, shape ``(5, 2)``, counter-clockwise.
    """
    half_length, half_width = hull_radius, 0.45 * hull_radius
    return np.array(
        [
            [half_length, 0.0],
            [0.2 * half_length, half_width],
            [-half_length, half_width],
            [-half_length, -half_width],
            [0.2 * half_length, -half_width],
        ]
    )


def hull_prism(hull_radius: float, height: float) -> tuple[np.ndarray, np.ndarray]:
    """A closed prism over :func:`hull_outline`, as Meshcat's triangle mesh wants it.

    Args:
        hull_radius: The hull's radius (m).
        height: The prism's height (m).

    Returns:
        ``(vertices (3, 10), faces (3, 16) int32)``.
    """
    outline = hull_outline(hull_radius)
    count = len(outline)
    bottom = np.column_stack([outline, np.zeros(count)])
    top = np.column_stack([outline, np.full(count, height)])
    vertices = np.vstack([bottom, top]).T
    faces = []
    for k in range(1, count - 1):  # fans over the convex outline
        faces.append([0, k + 1, k])
        faces.append([count, count + k, count + k + 1])
    for k in range(count):
        a, b = k, (k + 1) % count
        faces.append([a, b, count + b])
        faces.append([a, count + b, count + a])
    return vertices, np.array(faces, dtype=np.int32).T


def _rgba(color: str, alpha: float = 1.0) -> Rgba:
    return Rgba(*rgb(color), alpha)


class FleetVisualizer(LeafSystem):
    """Publishes the fleet to Meshcat every control period.

    Ports:
        fleet_state (input, 5 N): every vessel's ``[x, y, θ, vx, vy]`` side by side.

    The trails are the one thing not read from the context: a vessel's past positions are
    kept here, by step, as they are published (a trail is a drawing of history, and the
    context holds only the present). Publishing a step again overwrites it; a publish at
    ``t = 0`` starts new trails.

    Args:
        meshcat: Where to draw.
        spec: What to draw.
        options: How to draw it.
    """

    def __init__(self, meshcat: Meshcat, spec: SceneSpec, options: VisualizerOptions | None = None):
        super().__init__()
        self.meshcat = meshcat
        self.spec = spec
        self.options = options or VisualizerOptions()
        if self.options.trail_chunk_steps < 1:
            raise ValueError("trail_chunk_steps must be at least 1")
        self._count = len(spec.names)
        self._colors = vessel_colors(self._count, spec.leader)
        self._trail: dict[int, np.ndarray] = {}
        self._shown_chunks: set[tuple[int, int]] = set()
        self._edge_visible: dict[tuple[int, int], bool] = {}
        self._last_step = 0
        #: The simulated time of the last frame drawn (s), for a live clock.
        self.latest_time = 0.0
        self.grid = grid_over(*self._area()) if self.options.grid else None
        self.fleet_state_port = self.DeclareVectorInputPort("fleet_state", STATE_SIZE * self._count)
        self.DeclarePeriodicPublishEvent(spec.time_step, 0.0, self._publish)
        self.DeclareForcedPublishEvent(self._publish)
        self._draw_static_scene()

    # --- the scene that does not move -----------------------------------------------------

    def _draw_static_scene(self) -> None:
        meshcat, spec = self.meshcat, self.spec
        meshcat.Delete(ROOT)
        for k, (x, y, radius) in enumerate(spec.obstacles):
            shown = radius if radius > 0 else POINT_OBSTACLE_RADIUS
            path = f"{ROOT}/obstacles/{k}"
            meshcat.SetObject(path, Cylinder(shown, 0.4), _rgba(OBSTACLE_COLOR))
            meshcat.SetTransform(path, RigidTransform([x, y, 0.2]))
            if spec.influence_range:
                meshcat.SetObject(
                    f"{ROOT}/obstacles/{k}_influence",
                    Cylinder(radius + spec.influence_range, 0.005),
                    _rgba(OBSTACLE_COLOR, 0.06),
                )
                meshcat.SetTransform(f"{ROOT}/obstacles/{k}_influence", RigidTransform([x, y, 0.0]))
        goal = np.asarray(spec.goal, dtype=float)
        meshcat.SetObject(
            f"{ROOT}/goal/area", Cylinder(spec.goal_tolerance, 0.01), _rgba(GOAL_COLOR, 0.35)
        )
        meshcat.SetTransform(f"{ROOT}/goal/area", RigidTransform([*goal, _DISC_Z]))
        meshcat.SetObject(f"{ROOT}/goal/mark", Sphere(0.12), _rgba(GOAL_COLOR))
        meshcat.SetTransform(f"{ROOT}/goal/mark", RigidTransform([*goal, 0.12]))
        vertices, faces = hull_prism(spec.hull_radius, 0.1)
        for i, name in enumerate(spec.names):
            path = f"{ROOT}/vessels/{name}"
            meshcat.SetTriangleMesh(f"{path}/hull", vertices, faces, _rgba(self._colors[i]))
            meshcat.SetTransform(f"{path}/hull", RigidTransform([0.0, 0.0, _HULL_Z]))
            if self.options.detection_discs:
                meshcat.SetObject(
                    f"{path}/detection",
                    Cylinder(spec.detection_range, 0.005),
                    _rgba(self._colors[i], 0.08),
                )
        head_length = 0.6 * spec.hull_radius
        for j, i in spec.edges:
            path = self._edge_path(j, i)
            meshcat.SetObject(f"{path}/shaft", Cylinder(0.025, 1.0), _rgba(EDGE_COLOR, 0.8))
            meshcat.SetObject(
                f"{path}/head",
                MeshcatCone(head_length, 0.4 * head_length, 0.4 * head_length),
                _rgba(EDGE_COLOR, 0.9),
            )
        if self.grid is not None:
            starts, ends = self.grid.segments(_GRID_Z)
            meshcat.SetLineSegments(f"{ROOT}/grid", starts, ends, 1.0, _rgba(GRID_COLOR))
        if self.options.top_down:
            self._frame_top_down()
        else:
            # Perspective: from behind and above the fleet's start, looking toward the goal.
            start = np.mean(self.spec.initial_positions, axis=0)
            ahead = np.asarray(self.spec.goal, dtype=float) - start
            ahead = ahead / max(float(np.hypot(*ahead)), 1e-9)
            camera = [*(start - 7.0 * ahead), 5.0]
            meshcat.SetCameraPose(camera, [*(start + 4.0 * ahead), 0.0])

    def _area(self) -> tuple[np.ndarray, np.ndarray]:
        """Corners of the area to show: start, goal and obstacles, with a margin."""
        spec = self.spec
        points = np.vstack(
            [spec.initial_positions, np.asarray(spec.goal, dtype=float)[None, :]]
            + ([spec.obstacles[:, :2]] if len(spec.obstacles) else [])
        )
        return points.min(axis=0) - 2.0, points.max(axis=0) + 2.0

    def _frame_top_down(self) -> None:
        """Top-down orthographic camera over the start, the goal and the obstacles."""
        low, high = self._area()
        centre = 0.5 * (low + high)
        half = 0.5 * (high - low)
        # Meshcat's 2D mode draws the world's x-z plane seen along +y, its camera aimed at
        # the origin; turning the fleet's x-y plane up into it, centred on the origin (heights
        # then point toward the camera), gives the top-down view.
        self.meshcat.SetTransform(
            ROOT,
            RigidTransform(
                RotationMatrix.MakeXRotation(math.pi / 2), [-centre[0], 0.0, -centre[1]]
            ),
        )
        camera = RigidTransform([0.0, -10.0, 0.0])
        self.meshcat.Set2dRenderMode(camera, -half[0], half[0], -half[1], half[1])
        # Seen from above, the default side lights leave the hulls' tops dark: light evenly.
        self.meshcat.SetProperty("/Lights/AmbientLight/<object>", "intensity", 2.5)

    def legend(self) -> list[LegendEntry]:
        """Every glyph this view draws, and what it means."""
        spec = self.spec
        return legend_entries(
            spec.names,
            self._colors,
            spec.leader,
            spec.detection_range if self.options.detection_discs else None,
            spec.influence_range,
            spec.goal_tolerance,
            links=bool(spec.edges),
            trails=self.options.trails,
        )

    def replay_html(self) -> str:
        """The recorded run as one self-contained page, with its legend, clock and controls.

        Meshcat's ``StaticHtml()`` with the overlay of ``usv_drake.systems.view_guides``:
        call it after the run (``PublishRecording`` done).
        """
        duration = self._last_step * self.spec.time_step
        overlay = overlay_html(self.legend(), self.grid, duration)
        return with_overlay(self.meshcat.StaticHtml(), overlay)

    def _edge_path(self, sender: int, receiver: int) -> str:
        names = self.spec.names
        return f"{ROOT}/edges/{names[sender]}_to_{names[receiver]}"

    # --- what moves ----------------------------------------------------------------------

    def _publish(self, context) -> EventStatus:
        states = self.fleet_state_port.Eval(context).reshape(self._count, STATE_SIZE)
        if not np.isfinite(states).all():
            # A diverged state reaches no Drake call (a rotation refuses a NaN angle): the
            # simulation's monitor reports it, naming the vessel, after this publish.
            return EventStatus.Succeeded()
        step = round(context.get_time() / self.spec.time_step)
        self._last_step = step
        self.latest_time = float(context.get_time())
        time = self._recording_time(step)
        meshcat = self.meshcat
        for i, name in enumerate(self.spec.names):
            x, y, theta = states[i, :3]
            meshcat.SetTransform(
                f"{ROOT}/vessels/{name}",
                RigidTransform(RotationMatrix.MakeZRotation(theta), [x, y, 0.0]),
                time,
            )
        if self.spec.tracks is not None:
            self._publish_obstacles(context.get_time(), time)
        for j, i in self.spec.edges:
            self._publish_edge(j, i, states[j, :2], states[i, :2], time)
        if self.options.trails:
            self._publish_trails(step, states[:, :2])
        return EventStatus.Succeeded()

    def _publish_obstacles(self, now: float, time: float) -> None:
        """Moves the moving obstacles (and their influence discs) to where they are now."""
        tracks = self.spec.tracks
        here = obstacle_positions(tracks, now)
        for k in np.flatnonzero(tracks.moving):
            x, y = here[k]
            path = f"{ROOT}/obstacles/{k}"
            self.meshcat.SetTransform(path, RigidTransform([x, y, 0.2]), time)
            if self.spec.influence_range:
                self.meshcat.SetTransform(f"{path}_influence", RigidTransform([x, y, 0.0]), time)

    def _recording_time(self, step: int) -> float:
        """When step ``step`` goes into the animation (one frame per step).

        Meshcat puts a time into frame ``floor(time · fps)``; ``k · Δt · (1 / Δt)`` can land
        just below ``k``, so times carry a quarter frame's margin to stay in frame ``k``.
        """
        return (step + 0.25) * self.spec.time_step

    def _publish_edge(
        self, sender: int, receiver: int, start: np.ndarray, end: np.ndarray, time: float
    ) -> None:
        """An arrow from the sender's hull to the receiver's, hidden when out of range."""
        meshcat = self.meshcat
        path = self._edge_path(sender, receiver)
        gap = end - start
        distance = float(np.hypot(gap[0], gap[1]))
        radius = self.spec.hull_radius
        head_length = 0.6 * radius
        shaft = distance - 2.0 * radius - head_length
        out_of_range = (
            self.spec.communication_range is not None and distance > self.spec.communication_range
        )
        visible = shaft > 1e-3 and not out_of_range
        if time < self.spec.time_step or self._edge_visible.get((sender, receiver)) != visible:
            # Only changes go out (a property holds until the next keyframe), and step 0.
            self._edge_visible[(sender, receiver)] = visible
            meshcat.SetProperty(path, "visible", visible, time)
        if not visible:
            return
        heading = math.atan2(gap[1], gap[0])
        # The edge frame's +z points from sender to receiver, in the water plane.
        rotation = RotationMatrix(RollPitchYaw(0.0, math.pi / 2, heading))
        meshcat.SetTransform(path, RigidTransform(rotation, [*start, _EDGE_Z]), time)
        meshcat.SetTransform(f"{path}/shaft", self._shaft_pose(radius, shaft), time)
        meshcat.SetProperty(f"{path}/shaft", "scale", [1.0, 1.0, shaft], time)
        # MeshcatCone has its apex at its origin and opens toward +z: flip it to point ahead.
        meshcat.SetTransform(
            f"{path}/head",
            RigidTransform(RotationMatrix.MakeXRotation(math.pi), [0.0, 0.0, distance - radius]),
            time,
        )

    @staticmethod
    def _shaft_pose(radius: float, shaft: float) -> RigidTransform:
        # Drake's cylinder is centred on its origin along z: it starts one hull radius out.
        return RigidTransform([0.0, 0.0, radius + 0.5 * shaft])

    def _publish_trails(self, step: int, positions: np.ndarray) -> None:
        if step == 0:
            self._trail.clear()
            self._shown_chunks.clear()
            self.meshcat.Delete(f"{ROOT}/trails")
        self._trail[step] = positions.copy()
        chunk = self.options.trail_chunk_steps
        index = max(step - 1, 0) // chunk
        first = index * chunk
        steps = [k for k in range(first, step + 1) if k in self._trail]
        if len(steps) < 2:
            return
        points = np.stack([self._trail[k] for k in steps])  # (K, N, 2)
        for i, name in enumerate(self.spec.names):
            path = f"{ROOT}/trails/{name}/{index}"
            vertices = np.vstack([points[:, i, 0], points[:, i, 1], np.full(len(steps), _TRAIL_Z)])
            self.meshcat.SetLine(path, vertices, 2.0, _rgba(self._colors[i], 0.9))
            if (i, index) not in self._shown_chunks:
                # In a replay the piece appears once it has been sailed; live it shows now.
                self._shown_chunks.add((i, index))
                self.meshcat.SetProperty(path, "visible", False, 0.0)
                self.meshcat.SetProperty(path, "visible", True, self._recording_time(first + chunk))
