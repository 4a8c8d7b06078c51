"""Ready-made specs `compassgen init --template NAME` writes: values, and notes that say
where each value comes from. The repository's own compass.toml is the thesis template
as `compassgen init` writes it (a test keeps them equal)."""
from __future__ import annotations

from dataclasses import dataclass, field

from . import schema


@dataclass(frozen=True)
class SpecTemplate:
    title: str
    values: dict
    notes: dict = field(default_factory=dict)   # "table" or "table.key" -> text

    def render(self) -> str:
        return schema.render_toml(self.values, self.notes, self.title)


THESIS = SpecTemplate(
    title=("libcompass spec: the reference design (an AMR compass on an STM32F103, docs/thesis.md):\n"
           "its digital filters (section 4.2.5), software filters, heading and firmware loop.\n"
           "Every key is explained in docs/spec.md; `compassgen design` prints what it gives."),
    values={
        "library": {"prefix": "lc"},
        "sampling": {"rate_hz": 200.0, "data_format": "q15"},
        "fir": {"taps": 20, "passband_edge_hz": 50.0, "stopband_edge_hz": 80.0, "max_passband_ripple_db": 1.0,
                "window": "kaiser", "beta": "auto", "cutoff_hz": "auto"},
        "iir": {"family": "butterworth", "order": 5, "passband_edge_hz": 50.0, "stopband_edge_hz": 80.0,
                "max_passband_ripple_db": 1.0, "min_stopband_attenuation_db": 40.0, "max_error_lsb": 8.0,
                "structure": "auto"},
        "smoothing": {"limit": {"threshold": 2000, "max_rejects": 5}, "median": {"window": 5},
                      "mean": {"window": 8}, "median_average": {"window": 10}, "moving_average": {"window": 8}},
        "atan2": {"max_error_deg": 0.006, "method": "auto", "max_table_bytes": 512},
        "heading": {"mag_axes": ["+x", "+y", "+z"], "accel_axes": ["+x", "+y", "+z"],
                    "max_error_deg_by_tilt": [[60.0, 0.05], [85.0, 0.2]]},
        "declination": {"degrees": -1.0},
        "compass": {"mag_filters": ["median_average"], "accel_filters": ["median_average"]},
    },
    notes={
        "sampling.rate_hz": "The thesis designs its filters for fs = 200 Hz.",
        "sampling.data_format": "The Cortex-M3 target has no FPU.",
        "fir.taps": "Thesis: \"FIR by the Kaiser window, order 20\"; the project card says a 20-tap FIR. "
                    "We follow the card: 20 taps (order 19).",
        "fir.passband_edge_hz": "Thesis edges: passband 50 Hz, stopband 80 Hz.",
        "fir.max_passband_ripple_db": "The thesis states no ripple or attenuation target; 1 dB is our default.",
        "fir.beta": "The thesis gives no beta: scanned for the largest stopband attenuation at 20 taps.",
        "iir.order": "Thesis: 5th-order Butterworth, exactly the minimum order buttord gives for "
                     "1 dB / 40 dB at these edges.",
        "iir.min_stopband_attenuation_db": "The thesis states no target; 1 dB / 40 dB are our defaults.",
        "iir.max_error_lsb": "No more than the 8.36 LSB the thesis IIR was proven to before exact DC was "
                             "required. Here q15 proves 19.3 LSB, so the design takes q31 (0.50 LSB).",
        "smoothing": "The thesis gives no N or threshold; these are ours.",
        "smoothing.limit": "Reject a jump larger than 2000 counts; after 5 rejections in a row (25 ms at "
                           "200 Hz) accept the new level, so a genuine step is not held forever.",
        "smoothing.median_average": "The thesis's final choice: drop max and min of the last 10, average "
                                    "the other 8.",
        "atan2.max_error_deg": "About one output LSB (360/65536 deg) over all 2^32 int16 pairs.",
        "heading.mag_axes": "The thesis mounts the HMC1022/HMC1021 bridges and the ADXL345 with their axes "
                            "along the body axes: both maps are the identity.",
        "declination.degrees": "Thesis Table 5-4: Chengdu, \"1 deg W\", i.e. -1 deg. (The WMM gives about "
                               "-2.1 deg for Chengdu in mid-2017: latitude_deg = 30.67, longitude_deg = "
                               "104.06, date = 2017-06-01.)",
        "compass": "The thesis's final software filter, the median-average, on both sensors so that their "
                   "delays match (a longer accelerometer delay would tilt-compensate with stale gravity).",
    },
)

TEMPLATES: dict[str, SpecTemplate] = {"thesis": THESIS}
DEFAULT_TEMPLATE = "thesis"
