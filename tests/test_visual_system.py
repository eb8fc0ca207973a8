"""The visualiser's drawing logic, against a stand-in that records every Meshcat call."""

import math

import numpy as np
import pytest

from usv_drake.systems.visualizer import (
    ROOT,
    FleetVisualizer,
    SceneSpec,
    VisualizerOptions,
    hull_outline,
    hull_prism,
)


class RecordingMeshcat:
    """Duck-types the Meshcat methods the visualiser calls, keeping (method, args)."""

    def __init__(self):
        self.calls = []

    def __getattr__(self, method):
        def record(*args):
            self.calls.append((method, args))

        return record

    def find(self, method, path, *rest):
        return [
            a
            for m, a in self.calls
            if m == method and a[0] == path and a[1 : 1 + len(rest)] == rest
        ]


def spec(communication_range=None):
    return SceneSpec(
        names=["usv_1", "usv_2"],
        leader=1,
        obstacles=np.array([[3.0, 0.0, 0.5]]),
        goal=np.array([10.0, 0.0]),
        goal_tolerance=0.5,
        hull_radius=0.25,
        detection_range=1.0,
        edges=[(1, 0)],
        communication_range=communication_range,
        initial_positions=np.zeros((2, 2)),
        time_step=0.1,
        influence_range=1.0,
    )


def publish(visualizer, states, time):
    context = visualizer.CreateDefaultContext()
    context.SetTime(time)
    visualizer.fleet_state_port.FixValue(context, np.asarray(states, dtype=float).ravel())
    visualizer.ForcedPublish(context)


def test_hulls_follow_position_and_heading_and_the_arrow_joins_the_hulls():
    meshcat = RecordingMeshcat()
    visualizer = FleetVisualizer(meshcat, spec())
    states = [[0.0, 0.0, 0.3, 0.0, 0.0], [4.0, 3.0, -1.0, 0.0, 0.0]]
    publish(visualizer, states, 0.0)
    (pose_1,) = meshcat.find("SetTransform", f"{ROOT}/vessels/usv_1")
    X, time = pose_1[1], pose_1[2]
    np.testing.assert_allclose(X.translation(), [0.0, 0.0, 0.0], atol=0)
    assert math.atan2(X.rotation().matrix()[1, 0], X.rotation().matrix()[0, 0]) == pytest.approx(
        0.3
    )
    assert time == pytest.approx(0.025)  # frame 0, a quarter frame in
    edge = f"{ROOT}/edges/usv_2_to_usv_1"
    (frame,) = meshcat.find("SetTransform", edge)
    # The edge frame sits on the sender (usv_2) and its z axis points at the receiver.
    np.testing.assert_allclose(frame[1].translation()[:2], [4.0, 3.0])
    np.testing.assert_allclose(frame[1].rotation().matrix()[:2, 2], [-0.8, -0.6], atol=1e-12)
    (scale,) = meshcat.find("SetProperty", f"{edge}/shaft", "scale")
    assert scale[2][2] == pytest.approx(5.0 - 2 * 0.25 - 0.6 * 0.25)  # 5 m apart
    (head,) = meshcat.find("SetTransform", f"{edge}/head")
    assert head[1].translation()[2] == pytest.approx(5.0 - 0.25)  # tip at the receiver's hull
    assert meshcat.find("SetProperty", edge, "visible") == [(edge, "visible", True, 0.025)]


def test_a_link_out_of_communication_range_is_hidden():
    meshcat = RecordingMeshcat()
    visualizer = FleetVisualizer(meshcat, spec(communication_range=4.0))
    publish(visualizer, [[0, 0, 0, 0, 0], [3, 0, 0, 0, 0]], 0.0)
    publish(visualizer, [[0, 0, 0, 0, 0], [4.5, 0, 0, 0, 0]], 0.1)
    publish(visualizer, [[0, 0, 0, 0, 0], [4.6, 0, 0, 0, 0]], 0.2)  # unchanged: no keyframe
    edge = f"{ROOT}/edges/usv_2_to_usv_1"
    visibility = [args[2:] for args in meshcat.find("SetProperty", edge, "visible")]
    assert visibility == [(True, pytest.approx(0.025)), (False, pytest.approx(0.125))]


def test_trail_pieces_appear_in_the_replay_once_sailed():
    meshcat = RecordingMeshcat()
    visualizer = FleetVisualizer(meshcat, spec(), VisualizerOptions(trail_chunk_steps=5))
    for k in range(7):
        publish(visualizer, [[0.1 * k, 0, 0, 0, 0], [1.0, 0.2 * k, 0, 0, 0]], 0.1 * k)
    first = f"{ROOT}/trails/usv_2/0"
    lines = meshcat.find("SetLine", first)
    np.testing.assert_allclose(lines[-1][1][1], [0.0, 0.2, 0.4, 0.6, 0.8, 1.0])  # steps 0..5
    shown = [args[2:] for args in meshcat.find("SetProperty", first, "visible")]
    assert shown == [(False, 0.0), (True, pytest.approx(0.525))]  # at step 5
    second = meshcat.find("SetLine", f"{ROOT}/trails/usv_2/1")
    np.testing.assert_allclose(second[-1][1][1], [1.0, 1.2])  # steps 5..6, joined to the first


def test_top_down_by_default_and_3d_on_request():
    top = RecordingMeshcat()
    FleetVisualizer(top, spec())
    assert [m for m, _ in top.calls].count("Set2dRenderMode") == 1
    perspective = RecordingMeshcat()
    FleetVisualizer(perspective, spec(), VisualizerOptions(top_down=False))
    methods = [m for m, _ in perspective.calls]
    assert "Set2dRenderMode" not in methods and "SetCameraPose" in methods


def test_hull_shape_points_forward_and_is_closed():
    outline = hull_outline(0.25)
    assert outline[0].tolist() == [0.25, 0.0]  # the bow, on +x
    assert outline[:, 0].min() == -0.25 and np.abs(outline[:, 1]).max() == pytest.approx(0.1125)
    vertices, faces = hull_prism(0.25, 0.1)
    edges = {}
    for a, b, c in faces.T:
        for edge in ((a, b), (b, c), (c, a)):
            edges[tuple(sorted(edge))] = edges.get(tuple(sorted(edge)), 0) + 1
    assert set(edges.values()) == {2}  # every edge shared by two triangles: watertight
    assert vertices.shape == (3, 10) and faces.dtype == np.int32
