"""A run's figures as image files, written atomically."""

from pathlib import Path

from matplotlib import rc_context
from matplotlib.figure import Figure

from usv_drake.analysis.plots import FIGURES
from usv_drake.analysis.result import SimulationResult
from usv_drake.outputs.files import atomic_file

#: Image formats written by :func:`write_figures` by default.
FORMATS = ("png", "svg")

#: Every image format a figure can be written in (``--format``).
ALL_FORMATS = ("png", "svg", "pdf")

#: The salt of the element ids in SVGs: the same figure gives the same SVG in any process.
SVG_SALT = "usv_drake"

#: Resolution of the PNGs (dots per inch).
DPI = 150


def save_figure(figure: Figure, path: Path, dpi: int = DPI) -> None:
    """Saves a figure atomically; the suffix of ``path`` picks the format.

    Args:
        figure: The figure.
        path: The destination.
        dpi: Resolution of a PNG (dots per inch).
    """
    path = Path(path)
    # No date in the metadata: the same run gives the same SVG and PDF.
    metadata = {"Date": None} if path.suffix == ".svg" else None
    if path.suffix == ".pdf":
        metadata = {"CreationDate": None, "ModDate": None}
    # A fixed salt for the SVG's element ids (matplotlib draws a random one by default).
    with atomic_file(path, binary=True) as stream, rc_context({"svg.hashsalt": SVG_SALT}):
        figure.savefig(stream, format=path.suffix[1:], dpi=dpi, metadata=metadata)


def remove_titles(figure: Figure) -> Figure:
    """Removes a figure's title and its panels' titles (for a paper's own captions)."""
    if figure._suptitle is not None:  # noqa: SLF001 (matplotlib has no public getter)
        figure._suptitle.set_text("")
    for axes in figure.get_axes():
        for where in ("left", "center", "right"):
            axes.set_title("", loc=where)
    return figure


def write_figures(
    result: SimulationResult,
    folder: Path,
    formats: tuple[str, ...] = FORMATS,
    titles: bool = True,
) -> list[Path]:
    """Draws every figure of :data:`usv_drake.analysis.plots.FIGURES` in each format.

    Args:
        result: A finished run.
        folder: Where the files go (``<figure name>.<format>``).
        formats: Image formats (of :data:`ALL_FORMATS`).
        titles: Keep the figures' titles (``False``: none, for captions of your own).

    Returns:
        The files written, in order.
    """
    written = []
    for name, draw in FIGURES.items():
        figure = draw(result)
        if not titles:
            remove_titles(figure)
        for extension in formats:
            path = Path(folder) / f"{name}.{extension}"
            save_figure(figure, path)
            written.append(path)
    return written
