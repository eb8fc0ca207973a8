"""The ``usv-drake`` command line: one module per command, the parser in ``main``."""

from usv_drake.cli.main import main

__all__ = ["main"]
