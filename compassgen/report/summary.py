"""One-line summaries of each kernel's design figures (`compassgen design`)."""
from __future__ import annotations

from ..design.fixedpoint import LSB_DEG


def filter_summary(name: str, d) -> str:
    q = d.quantised_figures
    return (f"{name}: ripple {q.passband_ripple_db:.3f} dB, attenuation {q.stopband_attenuation_db:.2f} dB "
            f"(Q15), worst-case error <= {d.error_bound_lsb:.3f} LSB")


def smoothing_summary(name: str, d) -> str:
    return f"{d.name}: window {d.window}, worst-case error <= {d.error_bound_lsb} LSB"


def atan2_summary(name: str, d) -> str:
    return f"{name}: worst-case error <= {d.bound_deg:.6f} deg over all int16 pairs"


def heading_summary(name: str, d) -> str:
    return (f"{name}: fixed vs float64 <= {d.heading_bound_lsb * LSB_DEG:.6f} deg (magnetic), "
            f"{d.true_heading_bound_lsb * LSB_DEG:.6f} deg (true)")


def calibration_summary(name: str, d) -> str:
    return (f"{name}: correction with a checksummed parameter struct; on-device min/max and "
            f"ellipse fits (up to {d.ellipse_max_samples} samples)")


def compass_summary(name: str, d) -> str:
    return (f"{name}: mag {' -> '.join(d.mag_filters) or '(none)'}, "
            f"accel {' -> '.join(d.accel_filters) or '(none)'}")


def wmm_table_summary(name: str, d) -> str:
    e = d.errors
    return (f"{name}: {d.model} on {d.spec.date.isoformat()}, {d.rows} x {d.cols} nodes every "
            f"{d.spacing_mdeg / 1000:g} deg ({d.table_bytes} bytes), declination error <= "
            f"{e['declination_deg']:.3f} deg (measured), valid {d.valid_dates[0]} .. {d.valid_dates[1]}")


def disturbance_summary(name: str, d) -> str:
    s = d.spec
    return (f"{name}: |B| within {s.field_tolerance:g}, inclination within {s.inclination_tolerance_deg:g} deg "
            f"(smoothed over {1 << d.shift} samples), disturbed after {d.enter_samples} samples, released after "
            f"{d.release_samples}")
def setreset_summary(name: str, d) -> str:
    bound = f"corrected field within {d.correction_bound_counts:.4g} counts of the true one (no noise)"
    return f"{name}: pulse pair every {d.pulse_interval} samples, estimate shift {d.estimate_shift}; {bound}"


def frame_summary(name: str, d) -> str:
    a = d.accel
    limits = [f"accelerometer gains within {100 * a.max_gain_error:.3g} % of {d.nominal_gain:.6g}",
              f"cross-axis <= {100 * a.max_cross_axis:.3g} %", f"mounting rotation <= {a.max_alignment_deg:g} deg"]
    return f"{name}: " + ", ".join(limits)
