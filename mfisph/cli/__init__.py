"""The ``mfisph`` command line."""

from mfisph.cli.main import main

__all__ = ["main"]
