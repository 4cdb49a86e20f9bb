"""The check groups' figures: matplotlib's pyplot on the Agg backend (no display), and saving a figure to the PNG
a check names (:meth:`~.check.Context.figure`)."""

from __future__ import annotations

from pathlib import Path


def pyplot():
    """``matplotlib.pyplot`` with the Agg backend (imported on first use: a check without figures needs none)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: str | Path, dpi: int = 110) -> None:
    """Write ``fig`` as a PNG and release it."""
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
