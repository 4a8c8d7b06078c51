"""The World Magnetic Model evaluated on numpy arrays: many points at once.

`design.declination` evaluates single points with pygeomag (a port of NOAA's legacy WMM
C code). Building and checking the on-device declination table needs the field at a
hundred thousand points; pygeomag takes about 0.1 ms a point, this module about 1 us.
It is the same algorithm (legacy geomag.c: WGS-84 geodetic to geocentric, unnormalised
associated Legendre functions by recursion, time-adjusted Gauss coefficients, rotation
back to geodetic axes), written once per degree instead of once per point, reading the
coefficient files pygeomag ships. tests/design/test_wmm_table.py checks it against pygeomag at
random points (declination and inclination within 1e-9 deg, intensity within 1e-6 nT)
and against NOAA's published test values.

Not handled (outside what the table needs): the geographic poles themselves (|lat| = 90,
where the legacy code switches to a special case); `field` raises for them.
"""
from __future__ import annotations

import functools
import importlib.resources
from dataclasses import dataclass

import numpy as np

MAX_DEGREE = 12
A_KM, B_KM, RE_KM = 6378.137, 6356.7523142, 6371.2   # the legacy code's constants


@dataclass(frozen=True)
class Coefficients:
    model: str
    epoch: float
    release_date: str
    g: np.ndarray          # (13, 13) [n, m], unnormalised (Schmidt factors applied)
    h: np.ndarray
    g_dot: np.ndarray      # per year
    h_dot: np.ndarray

    @property
    def life_span(self) -> tuple[float, float]:
        return self.epoch, self.epoch + 5.0


@dataclass(frozen=True)
class Field:
    """Arrays, one value per point: declination and inclination in degrees (east and
    down positive), intensities in nT (north, east, down, horizontal, total)."""
    declination: np.ndarray
    inclination: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray

    @property
    def horizontal(self) -> np.ndarray:
        return np.hypot(self.x, self.y)

    @property
    def total(self) -> np.ndarray:
        return np.sqrt(self.x * self.x + self.y * self.y + self.z * self.z)


@functools.lru_cache(maxsize=None)
def coefficients(cof_file: str) -> Coefficients:
    """A pygeomag coefficient file ("wmm/WMM_2025.COF"), Schmidt normalisation undone."""
    text = (importlib.resources.files("pygeomag") / cof_file).read_text()
    lines = text.splitlines()
    epoch, model, release = lines[0].split()
    size = MAX_DEGREE + 1
    g, h, gd, hd = (np.zeros((size, size)) for _ in range(4))
    for line in lines[1:]:
        if line.startswith("9999"):
            break
        n, m, gnm, hnm, dg, dh = line.split()
        n, m = int(n), int(m)
        g[n, m], h[n, m], gd[n, m], hd[n, m] = float(gnm), float(hnm), float(dg), float(dh)
    norm = _schmidt_factors()
    return Coefficients(model, float(epoch), release, g * norm, h * norm, gd * norm, hd * norm)


def _schmidt_factors() -> np.ndarray:
    """S[n, m]: Schmidt semi-normalised -> unnormalised, as geomag.c computes snorm."""
    size = MAX_DEGREE + 1
    s = np.zeros((size, size))
    s[0, 0] = 1.0
    for n in range(1, size):
        s[n, 0] = s[n - 1, 0] * (2 * n - 1) / n
        for m in range(1, n + 1):
            j = 2.0 if m == 1 else 1.0
            s[n, m] = s[n, m - 1] * np.sqrt((n - m + 1) * j / (n + m))
    return s


def field(coeffs: Coefficients, latitude_deg, longitude_deg, altitude_km, year: float) -> Field:
    """The main field at the given points (broadcast arrays) and decimal year."""
    lat = np.asarray(latitude_deg, dtype=np.float64)
    lon = np.asarray(longitude_deg, dtype=np.float64)
    lat, lon, alt = np.broadcast_arrays(lat, lon, np.asarray(altitude_km, dtype=np.float64))
    if np.any(np.abs(lat) >= 90.0):
        raise ValueError("the geographic poles are not supported (|latitude| must be < 90 deg)")
    dt = year - coeffs.epoch
    a2, b2 = A_KM * A_KM, B_KM * B_KM
    c2, a4, b4 = a2 - b2, a2 * a2, b2 * b2
    c4 = a4 - b4
    srlat, crlat = np.sin(np.radians(lat)), np.cos(np.radians(lat))
    srlat2, crlat2 = srlat * srlat, crlat * crlat
    # geodetic -> geocentric (geomag.c)
    q = np.sqrt(a2 - c2 * srlat2)
    q1 = alt * q
    q2 = ((q1 + a2) / (q1 + b2)) ** 2
    ct = srlat / np.sqrt(q2 * crlat2 + srlat2)
    st = np.sqrt(1.0 - ct * ct)
    r = np.sqrt(alt * alt + 2.0 * q1 + (a4 - c4 * srlat2) / (q * q))
    d = np.sqrt(a2 * crlat2 + b2 * srlat2)
    ca = (alt + d) / r
    sa = c2 * crlat * srlat / (r * d)

    size = MAX_DEGREE + 1
    m_idx = np.arange(size)
    lon_r = np.radians(lon)[..., None]
    cp, sp = np.cos(m_idx * lon_r), np.sin(m_idx * lon_r)       # cos(m lon), sin(m lon)
    g = coeffs.g + dt * coeffs.g_dot
    h = coeffs.h + dt * coeffs.h_dot
    # unnormalised P[n, m] and dP/dtheta by the legacy recursion
    p = np.zeros((size, size) + lat.shape)
    dp = np.zeros_like(p)
    p[0, 0] = 1.0
    k = _recursion_k()
    bt = np.zeros_like(lat)
    bp = np.zeros_like(lat)
    br = np.zeros_like(lat)
    aor = RE_KM / r
    ar = aor * aor
    for n in range(1, size):
        ar = ar * aor
        for m in range(0, n + 1):
            if n == m:
                p[n, m] = st * p[n - 1, m - 1]
                dp[n, m] = st * dp[n - 1, m - 1] + ct * p[n - 1, m - 1]
            elif n == 1:
                p[n, m] = ct * p[n - 1, m]
                dp[n, m] = ct * dp[n - 1, m] - st * p[n - 1, m]
            else:
                p2 = p[n - 2, m] if m <= n - 2 else 0.0
                dp2 = dp[n - 2, m] if m <= n - 2 else 0.0
                p[n, m] = ct * p[n - 1, m] - k[n, m] * p2
                dp[n, m] = ct * dp[n - 1, m] - st * p[n - 1, m] - k[n, m] * dp2
            temp1 = g[n, m] * cp[..., m] + h[n, m] * sp[..., m]
            temp2 = g[n, m] * sp[..., m] - h[n, m] * cp[..., m]
            par = ar * p[n, m]
            bt = bt - ar * temp1 * dp[n, m]
            bp = bp + m * temp2 * par
            br = br + (n + 1) * temp1 * par
    bp = bp / st
    bx = -bt * ca - br * sa
    by = bp
    bz = bt * sa - br * ca
    bh = np.hypot(bx, by)
    return Field(declination=np.degrees(np.arctan2(by, bx)), inclination=np.degrees(np.arctan2(bz, bh)),
                 x=bx, y=by, z=bz)


@functools.lru_cache(maxsize=1)
def _recursion_k() -> np.ndarray:
    size = MAX_DEGREE + 1
    k = np.zeros((size, size))
    for n in range(2, size):
        for m in range(0, n + 1):
            k[n, m] = ((n - 1) ** 2 - m * m) / ((2 * n - 1) * (2 * n - 3))
    return k
