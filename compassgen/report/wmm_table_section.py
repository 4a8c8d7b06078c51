"""The report section of the on-device WMM table: its size, validity and the measured error
of every cell, on a map."""
from __future__ import annotations

import numpy as np

from ..design.declination import ERROR_UNIT_DEG
from .context import ReportContext, table
from .plotting import pyplot


def wmm_table_section(ctx: ReportContext, name: str, design) -> str:
    e = design.errors
    path = plot_table_errors(design, ctx.out_dir / "wmm_table_error.png")
    lines = ["## On-device World Magnetic Model table", "",
             f"{design.model} on {design.spec.date.isoformat()}, every {design.spacing_mdeg / 1000:g} deg from "
             f"{design.south_mdeg / 1000:g} to {design.north_mdeg / 1000:g} deg latitude ({design.rows} x "
             f"{design.cols} nodes, {design.table_bytes} bytes), valid {design.valid_dates[0]} .. "
             f"{design.valid_dates[1]} (declination drift <= {design.spec.max_drift_deg:g} deg outside the caution "
             f"zone). Error of the integer lookup against the full WMM, measured at {e['check_points']} points "
             f"({e['check_points_per_cell']} in every cell): declination <= {e['declination_deg']:.3f} deg "
             f"({e['declination_outside_caution_zone_deg']:.3f} deg outside the caution zone H < 6000 nT), "
             f"inclination <= {e['inclination_deg']:.3f} deg, total intensity <= {e['field_nt']:.0f} nT.", ""]
    lines += table(["latitude band", "declination error, max"],
                   [[f"{b['from_deg']:g} .. {b['to_deg']:g} deg", f"{b['declination_deg']:.3f} deg"]
                    for b in e["by_latitude"]])
    lines += ["", f"![{path.stem}]({path.name})", ""]
    return "\n".join(lines)


def plot_table_errors(design, path):
    """Each cell's measured worst declination error (what error_cdeg reports), on a map."""
    plt = pyplot()
    err = np.asarray(design.cell_error, dtype=float).reshape(design.rows - 1, design.cols) * ERROR_UNIT_DEG
    s = design.spacing_mdeg / 1000
    south = design.south_mdeg / 1000
    fig, ax = plt.subplots(figsize=(9, 4.2))
    image = ax.imshow(np.minimum(err, 2.0), origin="lower", aspect="auto", cmap="viridis",
                      extent=(-180, 180, south, south + s * (design.rows - 1)))
    fig.colorbar(image, ax=ax, label="declination error, deg (clipped at 2)")
    ax.set_xlabel("longitude, deg")
    ax.set_ylabel("latitude, deg")
    ax.set_title(f"{design.model} table every {s:g} deg: worst |table - WMM| per cell")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
