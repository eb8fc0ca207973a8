"""A run's figures as image files, written atomically."""

from pathlib import Path

from matplotlib.figure import Figure

from usv_drake.analysis.plots import FIGURES
from usv_drake.analysis.result import SimulationResult
from usv_drake.outputs.files import atomic_file

#: Image formats written by :func:`write_figures`.
FORMATS = ("png", "svg")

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
    # No date in the metadata: the same run gives the same SVG.
    metadata = {"Date": None} if path.suffix == ".svg" else None
    with atomic_file(path, binary=True) as stream:
        figure.savefig(stream, format=path.suffix[1:], dpi=dpi, metadata=metadata)


def write_figures(
    result: SimulationResult, folder: Path, formats: tuple[str, ...] = FORMATS
) -> list[Path]:
    """Draws every figure of :data:`usv_drake.analysis.plots.FIGURES` in each format.

    Args:
        result: A finished run.
        folder: Where the files go (``<figure name>.<format>``).
        formats: Image formats.

    Returns:
        The files written, in order.
    """
    written = []
    for name, draw in FIGURES.items():
        figure = draw(result)
        for extension in formats:
            path = Path(folder) / f"{name}.{extension}"
            save_figure(figure, path)
            written.append(path)
    return written
