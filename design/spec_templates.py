"""Ready-made specs `compassgen init --template NAME` writes: values, and notes that say
where each value comes from. The repository's own compass.toml is the thesis template
as `compassgen init` writes it (a test keeps them equal)."""
from __future__ import annotations

import copy
import datetime
from dataclasses import dataclass, field

from . import schema
from .sensors import sensor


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
        "target": {"core": "cortex-m3", "int_bits": "auto", "hardware_divide": "auto", "long_multiply": "auto",
                   "flash_bytes": 262144, "ram_bytes": 49152, "clock_hz": 72000000,
                   "on_device_fit": True},
        "sampling": {"rate_hz": 200.0, "data_format": "q15"},
        "fir": {"taps": 20, "passband_edge_hz": 50.0, "stopband_edge_hz": 80.0, "max_passband_ripple_db": 1.0,
                "window": "kaiser", "beta": "auto", "cutoff_hz": "auto"},
        "iir": {"family": "butterworth", "order": 5, "passband_edge_hz": 50.0, "stopband_edge_hz": 80.0,
                "max_passband_ripple_db": 1.0, "min_stopband_attenuation_db": 40.0, "max_error_lsb": 8.0,
                "structure": "auto"},
        "smoothing": {"limit": {"threshold": 2000, "max_rejects": 5}, "median": {"window": 5},
                      "mean": {"window": 8}, "median_average": {"window": 10}, "moving_average": {"window": 8},
                      "median_average_block": {"window": 10}},
        "atan2": {"max_error_deg": 0.006, "method": "auto", "max_table_bytes": 512},
        "heading": {"mag_axes": ["+x", "+y", "+z"], "accel_axes": ["+x", "+y", "+z"],
                    "max_error_deg_by_tilt": [[60.0, 0.05], [85.0, 0.2]]},
        "declination": {"degrees": -1.0},
        "setreset": {"pulse_interval": 5, "estimate_shift": 2, "max_drift_counts_per_s": 6.5536},
        "accelerometer": {"counts_per_g": 256.0, "corrected_counts_per_g": 8192, "max_gain_error": 0.15,
                          "max_cross_axis": 0.05, "max_alignment_deg": 10.0},
        "compass": {"mag_filters": ["median_average_block"], "accel_filters": ["median_average_block"],
                    "max_tilt_deg": 30.0},
        "disturbance": {"field_tolerance": 0.035, "inclination_tolerance_deg": 2.0, "release_ratio": 0.6,
                        "smoothing_s": 0.08, "min_duration_s": 0.1, "release_s": 0.5, "accel_tolerance": 0.1,
                        "field_counts": 8192, "gravity_counts": 8192, "inclination_deg": "auto", "hold_s": 10.0},
        "wmm_table": {"date": datetime.date(2027, 1, 1), "spacing_deg": 5.0, "min_latitude_deg": -60.0,
                      "max_latitude_deg": 75.0, "altitude_km": 0.0, "model": "auto", "max_drift_deg": 0.5,
                      "max_table_bytes": 16384},
    },
    notes={
        "target.core": "The thesis's STM32F103 is a Cortex-M3: 32-bit int, UDIV, UMULL/SMULL.",
        "target.flash_bytes": "The STM32F103RC: 256 KB flash, 48 KB RAM.",
        "target.clock_hz": "The STM32F103 runs at up to 72 MHz.",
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
        "smoothing.median_average": "The thesis's final choice in its sliding form: drop max and min of the "
                                    "last 10, average the other 8, a new output every sample.",
        "smoothing.median_average_block": "What the thesis describes: sort each block of 10, drop max and "
                                          "min, average the other 8 (one output per block).",
        "atan2.max_error_deg": "About one output LSB (360/65536 deg) over all 2^32 int16 pairs.",
        "heading.mag_axes": "The thesis mounts the HMC1022/HMC1021 bridges and the ADXL345 with their axes "
                            "along the body axes: both maps are the identity.",
        "declination.degrees": "Thesis Table 5-4: Chengdu, \"1 deg W\", i.e. -1 deg. (The WMM gives about "
                               "-2.1 deg for Chengdu in mid-2017: latitude_deg = 30.67, longitude_deg = "
                               "104.06, date = 2017-06-01.)",
        "setreset": "The thesis pulses the HMC1021/HMC1022 set/reset straps at power-up and periodically; "
                    "the rate is ours: a pair every 5 samples (40 Hz at 200 Hz), and k = 2 (the pair noise "
                    "averaged over about 4 pairs). Each pair's offset noise is held until the next pair: "
                    "with sparser pairs (20 samples) it dominates the heading noise at high inclination "
                    "(tests/design/test_end_to_end.py, docs/frames.md).",
        "setreset.max_drift_counts_per_s": "A bridge offset drifting 2 % of full scale per deg C (pessimistic) "
                                           "while the device warms by 0.01 deg C/s: 0.02 x 32768 x 0.01.",
        "accelerometer.counts_per_g": "ADXL345 at full resolution: 3.9 mg per LSB, 256 LSB/g.",
        "accelerometer.corrected_counts_per_g": "The correction maps 1 g to 8192 counts: its rounding (1/8192 g) "
                                                "then costs 0.007 deg of tilt instead of the raw 0.22 deg.",
        "accelerometer.max_gain_error": "The ADXL345 datasheet gives 230 to 282 LSB/g at full resolution "
                                        "(+-10 %); check it against your datasheet revision.",
        "accelerometer.max_alignment_deg": "The thesis measured level zero offsets of roll +0.3 deg and pitch "
                                           "+3 deg: a mounting rotation of about 3 deg.",
        "compass": "The thesis's final software filter, the median-average, in the block form the thesis "
                   "describes, on both sensors so that their delays match (a longer accelerometer delay would "
                   "tilt-compensate with stale gravity). A new heading once a block of 10 (20 Hz at 200 Hz), so the "
                   "step evaluates once a block: a third of the cycles of the sliding median_average, which "
                   "gives a heading every sample (docs/heading.md, \"The compass step's cost, and the block "
                   "chain\").",
        "compass.max_tilt_deg": "The thesis claims its heading for tilts up to 30 deg; the status word says when "
                                "the device is tilted further (the heading itself stays valid at any attitude).",
        "disturbance": "Not in the thesis: a compass used next to steel, motors and loudspeakers must say when "
                       "its field is disturbed. Defaults chosen on simulated disturbances and the real recordings "
                       "in data/ (docs/heading.md, \"Disturbance detection\").",
        "disturbance.min_duration_s": "Two evaluations of the block chain (20 Hz): one bad block is not a "
                                      "disturbance. With 0.05 s (one evaluation) the hand-held RepoIMU "
                                      "recording's smoothed inclination passes 2 deg for single evaluations "
                                      "(two false alarms).",
        "disturbance.field_counts": "compassgen calibrate's default radius: the calibrated |B| is 8192 counts.",
        "disturbance.gravity_counts": "The example firmware's accelerometer scale (8192 counts per g); the "
                                      "thesis's ADXL345 at full resolution gives 256 (compassgen init --accel "
                                      "adxl345).",
        "disturbance.inclination_deg": "The thesis gives a declination, not a location: the reference inclination "
                                       "is learned on the device during the calibration turn.",
        "wmm_table": "Not in the thesis (one location, Chengdu): a product sold in several regions sets the "
                     "declination from this table and a GPS fix (<prefix>_wmm_table_lookup, "
                     "<prefix>_heading_set_declination).",
    },
)

TEMPLATES: dict[str, SpecTemplate] = {"thesis": THESIS}
DEFAULT_TEMPLATE = "thesis"


def with_sensors(template: SpecTemplate, mag: str | None = None, accel: str | None = None) -> SpecTemplate:
    """`template` with the axis lines (and the accelerometer's counts per g) of the named
    parts for their typical mount (design/sensors.py, docs/sensors.md)."""
    values, notes = copy.deepcopy(template.values), dict(template.notes)
    for kind, name, key in (("mag", mag, "mag_axes"), ("accel", accel, "accel_axes")):
        if name is None:
            continue
        part = sensor(name, kind)
        values["heading"][key] = list(part.axes)
        checks = f" Check against the datasheet: {'; '.join(part.check)}." if part.check else ""
        notes[f"heading.{key}"] = (f"{part.part}, mounted flat, top up, its x axis forward (docs/sensors.md): "
                                   f"{part.registers}; {part.byte_order}.{checks}")
        if kind == "accel" and "disturbance" in values:
            values["disturbance"]["gravity_counts"] = part.counts_per_g
            notes["disturbance.gravity_counts"] = f"{part.part} at {part.default_range}: {part.counts_per_g} counts per g."
    return SpecTemplate(template.title, values, notes)
