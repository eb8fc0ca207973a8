"""Diagram graphs: Graphviz source that is identical for identical diagrams, and its SVG."""

import re
import shutil
import subprocess
from collections import Counter
from collections.abc import Iterable
from pathlib import Path

from pydrake.systems.framework import Diagram

from usv_drake.outputs.files import write_atomically

#: Graphviz does not finish laying out diagrams much larger than this many systems.
MAX_RENDERED_SYSTEMS = 400


def diagram_dot(diagram: Diagram, max_depth: int = 1, own: Iterable[str] | None = None) -> str:
    """The diagram's Graphviz source, identical for identical diagrams.

    Drake names graph nodes after system ids, which count every system the process has
    made, and lists edges in an order that varies between processes; ids are renumbered in
    order of appearance and edges sorted, so that committed graphs can be compared.

    Args:
        diagram: The diagram.
        max_depth: How many levels of nested diagrams to expand.
        own: The names of the fleet's own systems (``fleet.systems``): only they are
            grouped into vessels and links (see :func:`group_by_vessel`).

    Returns:
        The ``dot`` text.
    """
    text = canonical_ids(diagram.GetGraphvizString(max_depth=max_depth))
    return group_by_vessel(text, own)


def canonical_ids(dot_text: str) -> str:
    """Renumbers Drake's system ids (``s12``, ``cluster12…``, ``_12``) from 1 in order."""
    numbering: dict[str, str] = {}

    def renumber(match: re.Match) -> str:
        number = numbering.setdefault(match.group(2), str(len(numbering) + 1))
        return f"{match.group(1)}{number}"

    renumbered = re.sub(r"(\bs|\bcluster|digraph _)(\d+)", renumber, dot_text)
    return _sort_edge_runs(renumbered)


# Readable graphs: one box per vessel, the communication visible.

#: Systems that belong to one vessel: ``usv_3``, ``leader_6``, ``follower_3``, ``sensor_3``.
_VESSEL_SYSTEM = re.compile(r"^(usv|leader|follower|sensor)_(.+)$")
#: A communication link system: ``link_1_to_3``.
_LINK_SYSTEM = re.compile(r"^link_.+_to_.+$")
_NODE_START = re.compile(r"^(s\d+) \[")
_NODE_NAME = re.compile(r"^name=(.*)$", re.MULTILINE)
_NODE_PORT = re.compile(r'<TD PORT="(u\d+)"[^>]*>([^<]*)</TD>')
_EDGE = re.compile(r"^(s\d+):(y\d+):e -> (s\d+):(u\d+):w$")
_CLASS_LINE = re.compile(r"<B>usv_drake\.systems\.[a-z_]+\.(\w+)</B>")

#: How communication shows in the graph: links and what they carry, in the edge colour.
LINK_EDGE_STYLE = '[color="#3b5b92", fontcolor="#3b5b92", penwidth=2.0]'
#: The leader's state broadcast to every follower (velocity feed-forward).
BROADCAST_EDGE_STYLE = '[color="#d62728", style=dashed, penwidth=1.5]'


def group_by_vessel(dot_text: str, own: Iterable[str] | None = None) -> str:
    """Makes a fleet's graph readable: one box per vessel, communication drawn in colour.

    In every diagram of the graph (the top level, and nested ones when ``--depth`` expands
    them), the systems are regrouped into clusters: ``vessel usv_3`` holds ``usv_3``, its
    controller and ``sensor_3``; ``communication links`` holds every ``link_*``. Edges into
    and out of links are drawn blue and thick; the leader's state going to the followers'
    ``leader_state`` ports is dashed red. ``usv_drake.systems.<module>.`` is dropped from
    class names. The result depends only on the input text, so it is as deterministic as it.

    Only the fleet's own systems are grouped: a system of yours named like one of them
    (``usv_1_command_log``) stays outside the vessels' boxes. With ``own``, the fleet's
    systems are those it names; without it, those whose vessel part is shared by at least
    two systems (a vessel is a plant and a controller at least), the links, and the
    vectorised fleet's ``usv_fleet``.

    Args:
        dot_text: Graphviz source from :func:`canonical_ids`.
        own: The names of the fleet's own systems (``fleet.systems``), when known.

    Returns:
        The regrouped source.
    """
    lines = dot_text.split("\n")
    items, _ = _parse_graph(lines, 0)
    nodes = list(_node_items(items))
    names = {node_id: name for node_id, name, _ in nodes}
    groupable = _fleet_systems([name for name in names.values() if name], own)
    ports = {node_id: dict(_NODE_PORT.findall("\n".join(block))) for node_id, _, block in nodes}
    leaders = {n[len("leader_") :] for n in names.values() if n and n.startswith("leader_")}
    out: list[str] = []
    _emit(items, out, names, ports, leaders, [0], groupable)
    return "\n".join(out)


def _fleet_systems(names: list[str], own: Iterable[str] | None) -> set[str]:
    """The systems of ``names`` that belong to the fleet (see :func:`group_by_vessel`)."""
    if own is not None:
        return set(own) & set(names)
    tags = Counter(m.group(2) for m in map(_VESSEL_SYSTEM.match, names) if m)
    found = set()
    for name in names:
        vessel = _VESSEL_SYSTEM.match(name)
        if (vessel and tags[vessel.group(2)] >= 2) or name == "usv_fleet":
            found.add(name)
        elif _LINK_SYSTEM.match(name):
            found.add(name)
    return found


def _parse_graph(lines: list[str], index: int) -> tuple[list, int]:
    """Splits dot lines into plain lines, ``("node", id, name, lines)`` and subgraphs.

    A subgraph is ``("sub", header line, items, closing line)``. Parsing stops after the
    ``}`` that closes the current level (or at the end).
    """
    items: list = []
    while index < len(lines):
        line = lines[index]
        start = _NODE_START.match(line)
        if start:
            block = [line]
            while not lines[index].endswith(">];") and index + 1 < len(lines):
                index += 1
                block.append(lines[index])
            name = _NODE_NAME.search("\n".join(block))
            items.append(("node", start.group(1), name.group(1) if name else None, block))
        elif line.endswith("{"):
            inner, index = _parse_graph(lines, index + 1)
            closing = lines[index] if index < len(lines) else ""
            items.append(("sub", line, inner, closing))
        elif line == "}":
            return items, index
        else:
            items.append(line)
        index += 1
    return items, index


def _node_items(items: list):
    """Every ``(id, name, lines)`` node, at any depth."""
    for item in items:
        if isinstance(item, tuple) and item[0] == "node":
            yield item[1:]
        elif isinstance(item, tuple):
            yield from _node_items(item[2])


def _emit(
    items: list,
    out: list[str],
    names: dict,
    ports: dict,
    leaders: set,
    count: list,
    groupable: set[str],
) -> None:
    """Writes ``items`` back, this level's fleet systems grouped where the first one stood."""
    groups: dict[str, list[list[str]]] = {}
    loose: list[list[str]] = []
    for item in items:
        if isinstance(item, tuple) and item[0] == "node":
            block = [_CLASS_LINE.sub(r"<B>\1</B>", text) for text in item[3]]
            name = item[2] or ""
            vessel = _VESSEL_SYSTEM.match(name) if name in groupable else None
            if vessel:
                groups.setdefault(vessel.group(2), []).append(block)
            elif name in groupable and _LINK_SYSTEM.match(name):
                groups.setdefault("", []).append(block)  # "" is the links' group
            else:
                loose.append(block)
    placed = False
    for item in items:
        if isinstance(item, str):
            out.append(_style_edge(item, names, ports))
        elif item[0] == "sub":
            out.append(item[1])
            _emit(item[2], out, names, ports, leaders, count, groupable)
            out.append(item[3])
        elif not placed:
            placed = True
            for block in loose:
                out.extend(block)
            for tag, blocks in groups.items():
                count[0] += 1
                out.append(f"subgraph cluster_group{count[0]} {{")
                if tag == "":
                    out += ['label="communication links"', 'style="rounded,dashed"']
                    out.append('color="#3b5b92"')
                else:
                    # Named after the vessel's plant (usv_<tag>), which is the vessel's name.
                    title = f"vessel usv_{tag}" + (" (leader)" if tag in leaders else "")
                    out += [f'label="{title}"', 'style="rounded"', "color=gray40"]
                for block in blocks:
                    out.extend(block)
                out.append("}")


def _style_edge(line: str, names: dict, ports: dict) -> str:
    """Colours an edge that carries communication; other lines pass through."""
    edge = _EDGE.match(line)
    if not edge:
        return line
    source, _, target, target_port = edge.groups()
    if _LINK_SYSTEM.match(names.get(source) or "") or _LINK_SYSTEM.match(names.get(target) or ""):
        return f"{line} {LINK_EDGE_STYLE}"
    if ports.get(target, {}).get(target_port) == "leader_state":
        return f"{line} {BROADCAST_EDGE_STYLE}"
    return line


def _sort_edge_runs(dot_text: str) -> str:
    """Sorts each run of consecutive ``a -> b`` lines (their order carries no meaning)."""
    lines = dot_text.split("\n")
    out: list[str] = []
    run: list[str] = []
    for line in lines:
        if " -> " in line:
            run.append(line)
            continue
        out.extend(sorted(run, key=_natural_key))
        run = []
        out.append(line)
    out.extend(sorted(run, key=_natural_key))
    return "\n".join(out)


def _natural_key(line: str) -> list:
    """Sort key that orders ``s2`` before ``s10``."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", line)]


def render_svg(dot_text: str, path: Path, system_count: int) -> str | None:
    """Renders ``dot`` text to SVG with Graphviz when it is installed and can lay it out.

    Args:
        dot_text: Graphviz source.
        path: Where to write the SVG.
        system_count: Number of systems in the diagram (large ones are not rendered).

    Returns:
        ``None`` when the SVG was written, otherwise why it was not.
    """
    # The size rule comes first: it holds whether or not Graphviz is installed.
    if system_count > MAX_RENDERED_SYSTEMS:
        return f"{system_count} systems are more than Graphviz can lay out; wrote .dot only"
    dot = shutil.which("dot")
    if dot is None:
        return "Graphviz's dot is not installed (Debian package graphviz)"
    try:
        done = subprocess.run(
            [dot, "-Tsvg"], input=dot_text, capture_output=True, text=True, timeout=120, check=False
        )
    except subprocess.TimeoutExpired:
        return "Graphviz did not finish within 120 s; wrote .dot only"
    if done.returncode != 0:
        return f"Graphviz failed: {done.stderr.strip().splitlines()[0] if done.stderr else '?'}"
    write_atomically(path, done.stdout)
    return None


def write_diagram(
    diagram: Diagram, dot_path: Path, max_depth: int = 1, own: Iterable[str] | None = None
) -> str | None:
    """Writes ``diagram.dot`` always and the ``.svg`` beside it when Graphviz can.

    The graph groups the fleet's systems into one box per vessel and one for the links
    (:func:`group_by_vessel`); your own systems in the diagram stay outside them.

    Args:
        diagram: The diagram (the fleet's, or yours with the fleet in it).
        dot_path: Where the ``.dot`` goes; the SVG takes the same name with ``.svg``.
        max_depth: Nesting depth to expand (nested diagrams are drawn inside their box).
        own: The names of the fleet's own systems, ``fleet.systems``; without it they are
            recognised by their names.

    Returns:
        ``None`` when the SVG was written too, otherwise why it was not (Graphviz missing,
        or a diagram larger than it lays out).
    """
    text = diagram_dot(diagram, max_depth, own)
    write_atomically(dot_path, text)
    return render_svg(text, dot_path.with_suffix(".svg"), len(diagram.GetSystems()))
