"""The ``usv-drake`` command line: one module per command."""

from usv_drake.cli.app import main

__all__ = ["main"]
