"""matplotlib, loaded on first use with the Agg backend (no display needed). Plot
modules import it lazily so that importing the kernel registry pulls in no plotting
library: the sanitizer run preloads ASan, under which matplotlib's C extensions abort."""
from __future__ import annotations


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path, dpi: int, tight: bool = False):
    """Write a figure as PNG (no software tag: stable bytes) and release it."""
    from pathlib import Path

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if tight:
        fig.tight_layout()
    fig.savefig(path, dpi=dpi, metadata={"Software": None})
    pyplot().close(fig)
    return path
