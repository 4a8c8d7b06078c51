"""Magnetometer calibration (thesis section 5.2), by concern:

    fit2d.py     min/max and best-ellipse fits of level samples, conic geometry, level check
    fit3d.py     hard-iron sphere and ellipsoid fits (geometric: casadi/ipopt; algebraic: the C's)
    quality.py   the result (Calibration), input checks, quality figures, verdict thresholds
    kernel.py    the generated C kernel: parameter struct, bit-exact integer models (2-D fits)
    intmath.py   the integer steps the on-device fits share (moment sums, Cholesky, muldiv)
    kernel3d.py  the on-device 3-D fits (sphere, ellipsoid 7 and 10), bit-exact models
    online3d.py  their online mode (buffer of direction bins, adoption), bit-exact model

The design-time fitting API is re-exported here; the kernel's names are imported from
kernel.py.
"""
from .fit2d import (ELLIPSE_ALGORITHMS, EllipseGeometry, check_level_plane, conic_to_ellipse, ellipse_from_geometry,
                    fit_ellipse, fit_minmax, level_heading_deg, level_plane_tilt_deg, rotation2, wrap_deg)
from .fit3d import fit_ellipsoid, fit_sphere
from .quality import Calibration, CalibrationError, Quality, Verdict, identity_calibration

__all__ = [
    "ELLIPSE_ALGORITHMS", "Calibration", "CalibrationError", "EllipseGeometry", "Quality", "Verdict",
    "check_level_plane", "conic_to_ellipse", "ellipse_from_geometry", "fit_ellipse", "fit_ellipsoid", "fit_minmax",
    "fit_sphere", "identity_calibration", "level_heading_deg", "level_plane_tilt_deg", "rotation2", "wrap_deg",
]
