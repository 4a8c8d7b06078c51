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
            f"ellipse fits (any int16 samples, up to {d.ellipse_max_samples})")


def calibration3d_summary(name: str, d) -> str:
    return (f"{name}: on-device sphere (4) and ellipsoid (7, 10 parameters) fits, "
            f"{2 * len(d.axes)} coverage bins")


def compass_summary(name: str, d) -> str:
    return (f"{name}: mag {' -> '.join(d.mag_filters) or '(none)'}, "
            f"accel {' -> '.join(d.accel_filters) or '(none)'}")
