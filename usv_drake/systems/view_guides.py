"""What makes a Meshcat view of the fleet readable: a metre grid, a legend, a clock, controls.

Two parts:

- in the scene (live view and replay alike): a grid of square cells at a round spacing
  (1, 2 or 5 × 10ᵏ m, about ten cells across the area shown), drawn under everything;
- in ``replay.html``: an overlay, added to Meshcat's static page, with the simulated time
  (read from the animation's clock), the grid's spacing and a scale bar (measured from
  the camera, so it stays true when the page is resized or zoomed), a legend of every glyph
  drawn, and play/pause, a time scrubber and a speed selector, always visible.

The overlay's elements have ids (``usv-clock``, ``usv-legend``, ``usv-grid-label``,
``usv-scale-bar``, ``usv-play``, ``usv-scrub``, ``usv-speed``) and every legend entry a
``data-glyph``, so a test reads them back from the page.
"""

import html
import json
import math
from dataclasses import dataclass

import numpy as np

from usv_drake.palette import EDGE_COLOR, GOAL_COLOR, OBSTACLE_COLOR

#: The grid's colour, and how many cells it aims for across the wider side of the area.
GRID_COLOR = "#b8c4d0"
GRID_CELLS = 10

#: Fleets larger than this get one legend entry for all followers, not one each.
LEGEND_MAX_VESSELS = 12


def grid_spacing(extent: float, cells: int = GRID_CELLS) -> float:
    """The round spacing (1, 2 or 5 × 10ᵏ m) that gives about ``cells`` cells over ``extent``.

    Args:
        extent: The length to cover (m), positive.
        cells: About how many cells.

    Returns:
        The spacing (m).
    """
    raw = max(float(extent), 1e-9) / cells
    power = 10.0 ** math.floor(math.log10(raw))
    for step in (1.0, 2.0, 5.0, 10.0):
        if raw <= step * power * 1.0000001:
            return step * power
    return 10.0 * power


@dataclass(frozen=True)
class Grid:
    """A square grid over an area.

    Attributes:
        spacing: The side of a cell (m).
        low: The lower-left corner ``(x, y)``, a multiple of ``spacing``.
        high: The upper-right corner, a multiple of ``spacing``.
    """

    spacing: float
    low: tuple[float, float]
    high: tuple[float, float]

    def segments(self, height: float) -> tuple[np.ndarray, np.ndarray]:
        """Every grid line as a segment at ``height``: starts and ends, shape ``(3, K)``."""
        xs = np.arange(self.low[0], self.high[0] + 0.5 * self.spacing, self.spacing)
        ys = np.arange(self.low[1], self.high[1] + 0.5 * self.spacing, self.spacing)
        starts = [[x, self.low[1], height] for x in xs] + [[self.low[0], y, height] for y in ys]
        ends = [[x, self.high[1], height] for x in xs] + [[self.high[0], y, height] for y in ys]
        return np.array(starts, dtype=float).T, np.array(ends, dtype=float).T


def grid_over(low: np.ndarray, high: np.ndarray) -> Grid:
    """The grid that covers the area from ``low`` to ``high`` at a round spacing."""
    spacing = grid_spacing(float(np.max(np.asarray(high) - np.asarray(low))))
    corner_low = np.floor(np.asarray(low, dtype=float) / spacing) * spacing
    corner_high = np.ceil(np.asarray(high, dtype=float) / spacing) * spacing
    return Grid(spacing, tuple(corner_low.tolist()), tuple(corner_high.tolist()))


def format_length(metres: float) -> str:
    """``2 m``, ``0.5 m``, ``20 m``: a round length as the grid label says it."""
    return f"{metres:g} m"


@dataclass(frozen=True)
class LegendEntry:
    """One glyph of the view and what it means.

    Attributes:
        glyph: The kind (``hull``, ``detection``, ``link``, ``trail``, ``obstacle``,
            ``influence``, ``goal``).
        label: What it stands for, in words.
        color: Its colour ``#rrggbb``.
        shape: How the swatch is drawn: ``hull``, ``disc``, ``ring``, ``line``, ``arrow``.
        faint: Drawn faintly (the discs of a range).
    """

    glyph: str
    label: str
    color: str
    shape: str
    faint: bool = False


def legend_entries(
    names: list[str],
    colors: list[str],
    leader: int,
    detection_range: float | None,
    influence_range: float | None,
    goal_tolerance: float,
    links: bool,
    trails: bool,
) -> list[LegendEntry]:
    """The legend of a fleet's view: every glyph drawn, in the order of the scene's layers.

    Args:
        names: Vessel names, in fleet order.
        colors: Their colours.
        leader: Index of the leader.
        detection_range: Radius of the detection discs (``None``: not drawn).
        influence_range: Reach of the obstacles' repulsion (``None``: not drawn).
        goal_tolerance: Radius of the goal's disc.
        links: Whether communication links are drawn.
        trails: Whether trails are drawn.

    Returns:
        The entries.
    """
    entries = [LegendEntry("hull", f"{names[leader]} (leader)", colors[leader], "hull")]
    followers = [i for i in range(len(names)) if i != leader]
    if len(names) <= LEGEND_MAX_VESSELS:
        entries += [LegendEntry("hull", names[i], colors[i], "hull") for i in followers]
    elif followers:
        color = colors[followers[0]]
        entries.append(LegendEntry("hull", f"followers ({len(followers)})", color, "hull"))
    if detection_range is not None:
        label = f"detection range ({format_length(detection_range)})"
        entries.append(LegendEntry("detection", label, colors[leader], "disc", faint=True))
    if links:
        label = "communication link (sender → receiver)"
        entries.append(LegendEntry("link", label, EDGE_COLOR, "arrow"))
    if trails:
        entries.append(LegendEntry("trail", "path sailed", colors[leader], "line"))
    entries.append(LegendEntry("obstacle", "obstacle", OBSTACLE_COLOR, "disc"))
    if influence_range:
        label = f"obstacle's influence range (+{format_length(influence_range)})"
        entries.append(LegendEntry("influence", label, OBSTACLE_COLOR, "ring", faint=True))
    label = f"goal (arrival within {format_length(goal_tolerance)})"
    entries.append(LegendEntry("goal", label, GOAL_COLOR, "disc"))
    return entries


def _swatch(entry: LegendEntry) -> str:
    """An inline SVG of the glyph, 28 × 16 px."""
    c = entry.color
    if entry.shape == "hull":
        body = f'<polygon points="26,8 17,2 3,2 3,14 17,14" fill="{c}"/>'
    elif entry.shape == "disc":
        opacity = 0.25 if entry.faint else 1.0
        body = f'<circle cx="14" cy="8" r="7" fill="{c}" fill-opacity="{opacity}"/>'
    elif entry.shape == "ring":
        body = (
            f'<circle cx="14" cy="8" r="7" fill="{c}" fill-opacity="0.12" '
            f'stroke="{c}" stroke-opacity="0.5"/><circle cx="14" cy="8" r="3" fill="{c}"/>'
        )
    elif entry.shape == "arrow":
        body = (
            f'<line x1="2" y1="8" x2="19" y2="8" stroke="{c}" stroke-width="3"/>'
            f'<polygon points="27,8 19,3 19,13" fill="{c}"/>'
        )
    else:  # line
        body = (
            f'<polyline points="2,12 10,6 18,10 26,4" fill="none" stroke="{c}" stroke-width="2"/>'
        )
    return f'<svg width="28" height="16" viewBox="0 0 28 16" aria-hidden="true">{body}</svg>'


_STYLE = """
#usv-overlay { position: fixed; inset: 0; pointer-events: none; z-index: 10;
  font: 13px/1.35 system-ui, -apple-system, "Segoe UI", sans-serif; color: #1b1f24; }
#usv-overlay .usv-box { position: absolute; pointer-events: auto;
  background: rgba(255, 255, 255, 0.92); border: 1px solid #c6ced6; border-radius: 6px;
  padding: 6px 9px; box-shadow: 0 1px 3px rgba(0, 0, 0, 0.15); }
#usv-legend { top: 30px; right: 8px; max-height: 70vh; overflow: auto; }
#usv-legend h2 { font-size: 13px; margin: 0 0 4px 0; }
#usv-legend ul { list-style: none; margin: 0; padding: 0; }
#usv-legend li { display: flex; align-items: center; gap: 6px; margin: 2px 0; }
#usv-clock { top: 8px; left: 8px; font-size: 18px; font-variant-numeric: tabular-nums; }
#usv-scale { bottom: 64px; left: 8px; }
#usv-scale-bar { height: 6px; background: #1b1f24; margin-top: 3px; }
#usv-controls { bottom: 8px; left: 8px; right: 8px; display: flex; align-items: center;
  gap: 10px; }
#usv-controls button { font: inherit; min-width: 64px; }
#usv-scrub { flex: 1; }
"""

_SCRIPT = """
(function () {
  const config = JSON.parse(document.getElementById("usv-config").textContent);
  const clock = document.getElementById("usv-clock");
  const scrub = document.getElementById("usv-scrub");
  const play = document.getElementById("usv-play");
  const speed = document.getElementById("usv-speed");
  const bar = document.getElementById("usv-scale-bar");
  const barLabel = document.getElementById("usv-scale-label");
  const animator = () => (window.viewer ? window.viewer.animator : null);
  let scrubbing = false;
  play.addEventListener("click", () => {
    const a = animator();
    if (!a) return;
    if (a.playing) { a.pause(); } else {
      if (a.duration > 0 && a.time >= a.duration - 1e-6) { a.reset(); }
      a.play();
    }
  });
  scrub.addEventListener("input", () => {
    const a = animator();
    if (!a) return;
    scrubbing = true;
    a.pause();
    a.seek(parseFloat(scrub.value));
    a.display_progress(parseFloat(scrub.value));
  });
  scrub.addEventListener("change", () => { scrubbing = false; });
  speed.addEventListener("change", () => {
    const a = animator();
    if (a) { a.mixer.timeScale = parseFloat(speed.value); }
  });
  function metresPerPixel() {
    const v = window.viewer;
    if (!v || !v.camera || !v.renderer) return null;
    const camera = v.camera, width = v.renderer.domElement.clientWidth;
    if (!camera.isOrthographicCamera || !width) return null;
    return (camera.right - camera.left) / camera.zoom / width;
  }
  function tick() {
    const a = animator();
    if (a) {
      const t = Math.min(a.time || 0, config.duration);
      clock.textContent = "t = " + t.toFixed(1) + " s";
      clock.dataset.time = String(t);
      if (!scrubbing) { scrub.value = String(t); }
      play.textContent = a.playing ? "Pause" : "Play";
    }
    const perPixel = metresPerPixel();
    if (perPixel) {
      // The bar is the longest whole number of grid cells that fits in 160 px.
      const cells = Math.max(1, Math.floor(160 * perPixel / config.spacing));
      const metres = cells * config.spacing;
      bar.style.width = (metres / perPixel).toFixed(1) + "px";
      bar.dataset.metres = String(metres);
      bar.dataset.pixels = (metres / perPixel).toFixed(3);
      barLabel.textContent = parseFloat(metres.toPrecision(6)) + " m";
    }
    window.requestAnimationFrame(tick);
  }
  window.requestAnimationFrame(tick);
})();
"""

#: Playback speeds offered (multiples of real time).
SPEEDS = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)


def overlay_html(entries: list[LegendEntry], grid: Grid | None, duration: float) -> str:
    """The overlay's HTML: legend, clock, grid label and scale bar, and the controls.

    Args:
        entries: The legend (:func:`legend_entries`).
        grid: The grid drawn in the scene (``None``: none).
        duration: The animation's length (s).

    Returns:
        HTML to put at the end of the page's ``<body>``.
    """
    spacing = grid.spacing if grid is not None else 1.0
    options = "".join(
        f'<option value="{s:g}"{" selected" if s == 1.0 else ""}>{s:g}×</option>' for s in SPEEDS
    )
    config = json.dumps({"spacing": spacing, "duration": duration})
    return (
        f"<style>{_STYLE}</style>"
        '<div id="usv-overlay">'
        '<div id="usv-clock" class="usv-box" data-time="0">t = 0.0 s</div>'
        f"{_legend_html(entries, grid)}"
        '<div id="usv-scale" class="usv-box"><span id="usv-scale-label">'
        f"{format_length(spacing)}</span>"
        '<div id="usv-scale-bar" style="width: 0px"></div></div>'
        '<div id="usv-controls" class="usv-box">'
        '<button id="usv-play" type="button">Play</button>'
        f'<input id="usv-scrub" type="range" min="0" max="{duration:g}" step="any" value="0"'
        ' aria-label="simulated time (s)">'
        '<label>speed <select id="usv-speed">'
        f"{options}</select></label></div>"
        "</div>"
        f'<script type="application/json" id="usv-config">{config}</script>'
        f"<script>{_SCRIPT}</script>"
    )


def _legend_html(entries: list[LegendEntry], grid: Grid | None) -> str:
    """The legend's box: every glyph, then the grid's spacing."""
    items = "".join(
        f'<li data-glyph="{e.glyph}">{_swatch(e)}<span>{html.escape(e.label)}</span></li>'
        for e in entries
    )
    if grid is not None:
        items += (
            f'<li data-glyph="grid"><svg width="28" height="16" aria-hidden="true">'
            f'<path d="M0 4H28M0 12H28M6 0V16M20 0V16" stroke="{GRID_COLOR}"/></svg>'
            f'<span id="usv-grid-label">grid: {format_length(grid.spacing)} squares</span></li>'
        )
    return f'<div id="usv-legend" class="usv-box"><h2>Legend</h2><ul>{items}</ul></div>'


_LIVE_SCRIPT = """
(function () {
  const clock = document.getElementById("usv-clock");
  async function tick() {
    try {
      const reply = await fetch("time", {cache: "no-store"});
      const t = (await reply.json()).t;
      clock.textContent = "t = " + t.toFixed(1) + " s";
      clock.dataset.time = String(t);
    } catch (error) {
      clock.textContent += " (run ended)";
      return;
    }
    window.setTimeout(tick, 200);
  }
  tick();
})();
"""


def live_page_html(meshcat_url: str, entries: list[LegendEntry], grid: Grid | None) -> str:
    """A page that shows the live Meshcat view with the legend and the simulated time.

    The view is Meshcat's own page in a frame; the clock asks the page's server for the
    simulated time (``time``, JSON ``{"t": seconds}``) five times a second. There is no
    scale bar: the view's camera, in another page, cannot be read from this one.

    Args:
        meshcat_url: The live view's address.
        entries: The legend (:func:`legend_entries`).
        grid: The grid drawn in the scene (``None``: none).

    Returns:
        The page.
    """
    url = html.escape(meshcat_url, quote=True)
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        "<title>usv-drake live view</title>"
        "<style>html, body { margin: 0; height: 100%; overflow: hidden; }"
        " #usv-live { border: 0; width: 100vw; height: 100vh; }"
        " #usv-plain { bottom: 8px; left: 8px; }"
        f"{_STYLE} #usv-clock {{ left: 92px; }}"  # beside Meshcat's own rate chart
        "</style></head><body>"
        f'<iframe id="usv-live" src="{url}" title="Meshcat live view"></iframe>'
        '<div id="usv-overlay">'
        '<div id="usv-clock" class="usv-box" data-time="0">t = 0.0 s</div>'
        f"{_legend_html(entries, grid)}"
        f'<div id="usv-plain" class="usv-box"><a href="{url}">Meshcat alone</a></div>'
        "</div>"
        f"<script>{_LIVE_SCRIPT}</script></body></html>"
    )


def with_overlay(static_html: str, overlay: str) -> str:
    """Meshcat's static page with the overlay added at the end of its body.

    Raises:
        ValueError: When the page has no ``</body>`` (not Meshcat's static page).
    """
    at = static_html.rfind("</body>")
    if at < 0:
        raise ValueError("not Meshcat's static page: no </body>")
    return static_html[:at] + overlay + "\n" + static_html[at:]
