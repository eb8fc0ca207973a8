"""Diagram graphs a person can read: one box per vessel, communication in colour."""

import dataclasses
import re
import shutil
import subprocess
import sys

import pytest

from usv_drake import build_fleet
from usv_drake.cli import main
from usv_drake.outputs.graphs import (
    BROADCAST_EDGE_STYLE,
    LINK_EDGE_STYLE,
    MAX_RENDERED_SYSTEMS,
    diagram_dot,
    render_svg,
)

from .conftest import ROOT, SCENARIOS

REFERENCE = SCENARIOS / "paper_reference.yaml"


def clusters(dot_text: str) -> dict[str, list[str]]:
    """Label of each grouping cluster -> names of the systems inside it."""
    found = {}
    for block in re.findall(r"subgraph cluster_group\d+ \{\n(.*?)\n\}\n", dot_text, re.S):
        label = re.match(r'label="([^"]*)"', block).group(1)
        found[label] = re.findall(r"^name=(\S+)$", block, re.M)
    return found


def test_each_vessel_is_one_box_and_the_links_have_theirs(reference_scenario):
    text = diagram_dot(build_fleet(reference_scenario).diagram)
    groups = clusters(text)
    for k in range(1, 6):
        assert sorted(groups[f"vessel usv_{k}"]) == [f"follower_{k}", f"sensor_{k}", f"usv_{k}"]
    assert sorted(groups["vessel usv_6 (leader)"]) == ["leader_6", "sensor_6", "usv_6"]
    assert sorted(groups["communication links"]) == [
        "link_1_to_3",
        "link_4_to_5",
        "link_6_to_1",
        "link_6_to_2",
        "link_6_to_4",
    ]
    # Class names are short; every system is still drawn exactly once.
    assert "usv_drake.systems" not in text and "<B>UsvPlant</B>" in text
    systems = build_fleet(reference_scenario).diagram.GetSystems()
    assert len(re.findall(r"^s\d+ \[", text, re.M)) == len(systems)


def test_communication_edges_are_coloured(reference_scenario):
    text = diagram_dot(build_fleet(reference_scenario).diagram)
    link_edges = [line for line in text.splitlines() if line.endswith(LINK_EDGE_STYLE)]
    # Each of the 5 links: the sender's state in, the message out (a link of unlimited
    # range has no receiver input; with a range, the receiver's state goes in too).
    assert len(link_edges) == 2 * 5
    ranged = dataclasses.replace(
        reference_scenario,
        communication=dataclasses.replace(reference_scenario.communication, range=10.0),
    )
    ranged_text = diagram_dot(build_fleet(ranged).diagram)
    assert len([line for line in ranged_text.splitlines() if line.endswith(LINK_EDGE_STYLE)]) == 15
    broadcast = [line for line in text.splitlines() if line.endswith(BROADCAST_EDGE_STYLE)]
    assert len(broadcast) == 5  # the leader's state to each follower's leader_state
    plain = [line for line in text.splitlines() if " -> " in line and "[" not in line]
    assert plain  # the rest stays as Drake draws it


def test_graph_text_is_identical_across_processes():
    script = (
        "import sys\n"
        "from usv_drake import build_fleet, load_scenario\n"
        "from usv_drake.outputs.graphs import diagram_dot\n"
        "sys.stdout.write(diagram_dot(build_fleet(load_scenario(sys.argv[1])).diagram, 2))\n"
    )
    runs = [
        subprocess.run(
            [sys.executable, "-c", script, str(REFERENCE)],
            capture_output=True,
            text=True,
            check=True,
            cwd=ROOT,
            env={"PYTHONHASHSEED": seed, "PATH": "/usr/bin:/bin"},
        ).stdout
        for seed in ("1", "2")
    ]
    assert runs[0] == runs[1] and runs[0].startswith("digraph")


def test_diagram_depth_option_and_svg(tmp_path, capsys):
    out = tmp_path / "graph.dot"
    assert main(["diagram", str(REFERENCE), "--out", str(out), "--depth", "2"]) == 0
    assert 'label="vessel usv_6 (leader)"' in out.read_text()
    assert main(["diagram", str(REFERENCE), "--out", str(out), "--depth", "0"]) == 2
    assert "error: --depth: must be at least 1" in capsys.readouterr().err


@pytest.mark.skipif(
    shutil.which("dot") is None, reason="Graphviz's dot is not installed (Debian package graphviz)"
)
def test_diagram_writes_an_svg_beside_the_dot_when_graphviz_is_installed(tmp_path):
    out = tmp_path / "graph.dot"
    assert main(["diagram", str(REFERENCE), "--out", str(out), "--depth", "2"]) == 0
    svg = out.with_suffix(".svg").read_text()
    assert svg.lstrip().startswith("<?xml") and "vessel usv_3" in svg


def test_without_graphviz_the_diagram_says_why_there_is_no_svg(tmp_path, monkeypatch):
    monkeypatch.setattr("usv_drake.outputs.graphs.shutil.which", lambda name: None)
    why = render_svg("digraph { a -> b }", tmp_path / "g.svg", 3)
    assert why == "Graphviz's dot is not installed (Debian package graphviz)"
    assert not (tmp_path / "g.svg").exists()


def test_a_fleet_too_large_for_graphviz_gets_only_dot_and_a_reason(tmp_path):
    path = tmp_path / "huge.svg"
    why = render_svg("digraph { a -> b }", path, MAX_RENDERED_SYSTEMS + 1)
    assert why is not None and "more than Graphviz can lay out" in why
    assert not path.exists()


def test_a_fleet_nested_in_a_larger_diagram_is_grouped_when_expanded(reference_scenario):
    from pydrake.systems.framework import DiagramBuilder

    builder = DiagramBuilder()
    builder.AddSystem(build_fleet(reference_scenario).diagram)
    outer = builder.Build()
    assert "cluster_group" not in diagram_dot(outer, 1)  # the fleet is one box at depth 1
    groups = clusters(diagram_dot(outer, 2))
    assert sorted(groups["vessel usv_6 (leader)"]) == ["leader_6", "sensor_6", "usv_6"]
    assert len(groups["communication links"]) == 5
