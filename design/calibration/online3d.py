"""The online mode of the on-device 3-D calibration (`<prefix>_cal3d_online_*` in
`<prefix>_cal3d_online.c`): a bounded buffer of samples spread over the sphere, refitted
when enough new directions arrive, the new parameters adopted only when they fit the
buffer better, and never by more than a stated step. Bit-exact model of the C.

Buffer. BINS = 96 direction bins, a cube map (6 faces x 4 x 4 cells) of v = raw - centre,
centre = the adopted calibration's offset, or before the first adoption the centre of the
running box of every sample seen. Each bin keeps its newest sample (int16 x 3): old
directions are refreshed as the device turns, and 96 x 6 = 576 bytes bound the memory.

Refit (`refit_model`), when at least REFIT_FRESH bins were written since the last one (add
returns 1 then): the buffered samples go through lc_cal3d_add / finish (kernel3d.py),
trying the largest model the number of filled bins and `max_model` allow (10 from 56
bins, 7 from 40, the sphere from 24) and the smaller ones when it is refused. The fit is
judged on the buffer itself, with the geometric error both calibrations are measured by:

    error = sqrt(mean over the buffer of (|C(p)| - radius)^2) / radius   (Q16)

C(p) = lc_cal_correct(params, p). A candidate is adopted only when its error is below the
adopted calibration's error on the same buffer (before the first adoption: always).

No heading jumps: with max_step > 0 (output counts) and a calibration already adopted, the
change of every buffered sample's corrected vector, max |C_new(p) - C_old(p)|, must not
exceed max_step; when the fit moves further, the adoption is a step towards it: the
offsets and matrix entries (at the larger shift) moved by 2^-j of the way, j = 1..8, the
first j whose change is within max_step (and whose error is still lower). The change is
affine in p, so its size over the convex hull of the buffered samples is largest at a
sample: for every field in that hull the corrected vector moves by at most max_step + 2
counts per adoption (the 2 covers the rounding of the two int16 outputs), and the heading
by at most asin((max_step + 2) / H), H the corrected horizontal field (radius cos I at
inclination I). Example: radius 8192, max_step 64: 0.46 degrees at I = 0, 0.92 at 60,
2.6 at 80.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .. import fixedpoint as fx
from .intmath import box_centre, isqrt, muldiv, tdiv
from .kernel import MAX_RADIUS, CalParams, correct_model, identity_params
from .kernel3d import ELLIPSOID7, ELLIPSOID10, MODELS, SPHERE, Report3d, accumulate3d, finish_model

CELLS = 4
BINS = 6 * CELLS * CELLS
REFIT_FRESH = 16
MODEL_BINS = {ELLIPSOID10: 56, ELLIPSOID7: 40, SPHERE: 24}   # filled bins a model needs
BLEND_STEPS = 8
ERROR_NONE = 65535


@dataclass
class OnlineState:
    """Model of <prefix>_cal3d_online_t."""

    radius: int
    max_step: int
    max_model: int
    params: CalParams = field(default_factory=identity_params)
    samples: list = field(default_factory=lambda: [(0, 0, 0)] * BINS)
    filled: set = field(default_factory=set)
    fresh: set = field(default_factory=set)
    box_lo: list = field(default_factory=lambda: [0, 0, 0])
    box_hi: list = field(default_factory=lambda: [0, 0, 0])
    seen: int = 0
    error: int = ERROR_NONE
    calibrated: bool = False


@dataclass
class OnlineReport:
    """Model of <prefix>_cal3d_online_report_t."""

    fit: Report3d = field(default_factory=Report3d)   # of the last model tried
    status: str = "ERR_TOO_FEW"
    bins: int = 0
    error_before: int = ERROR_NONE
    error_after: int = ERROR_NONE
    change: int = 0
    adopted: int = 0              # 0 no, 1 the fit, 2 a step towards it (max_step)
    step: int = 0                 # j of the step 2^-j (0: the whole way)


def init_model(radius: int, max_step: int, max_model: int) -> OnlineState | None:
    """None where the C's init refuses the arguments (ERR_PARAMS)."""
    if not 1 <= radius <= MAX_RADIUS or max_model not in MODELS:
        return None
    return OnlineState(radius=radius, max_step=max_step, max_model=max_model)


def centre_of(st: OnlineState) -> list[int]:
    if st.calibrated:
        return [fx.round_shift(o, 8) for o in st.params.offset]
    return [box_centre(lo, hi) for lo, hi in zip(st.box_lo, st.box_hi)]


def bin_of(v) -> int | None:
    """Cube-map bin of a direction (None for the zero vector)."""
    mags = [abs(c) for c in v]
    face = max(range(3), key=lambda i: (mags[i], -i))        # the first of equal magnitudes
    m = mags[face]
    if m == 0:
        return None
    a, b = v[(face + 1) % 3], v[(face + 2) % 3]
    cells = [min(CELLS - 1, tdiv(2 * (c + m), m)) for c in (a, b)]
    return (2 * face + (1 if v[face] < 0 else 0)) * CELLS * CELLS + cells[0] * CELLS + cells[1]


def add_model(st: OnlineState, raw) -> int:
    """lc_cal3d_online_add: 1 when a refit is due."""
    raw = [int(v) for v in raw]
    if st.seen == 0:
        st.box_lo, st.box_hi = raw[:], raw[:]
    st.box_lo = [min(a, b) for a, b in zip(st.box_lo, raw)]
    st.box_hi = [max(a, b) for a, b in zip(st.box_hi, raw)]
    st.seen = min(st.seen + 1, 2**32 - 1)
    b = bin_of([r - c for r, c in zip(raw, centre_of(st))])
    if b is not None:
        st.samples[b] = tuple(raw)
        st.filled.add(b)
        st.fresh.add(b)
    return due_model(st)


def due_model(st: OnlineState) -> int:
    return int(len(st.fresh) >= REFIT_FRESH and len(st.filled) >= MODEL_BINS[SPHERE])


def buffered(st: OnlineState) -> list:
    return [st.samples[b] for b in sorted(st.filled)]


def buffer_error(params: CalParams, samples, radius: int) -> int:
    """sqrt(mean (|C(p)| - radius)^2) / radius, Q16, saturating."""
    total = 0
    for p in samples:
        c = [int(v) for v in correct_model(params, p)]
        dev = isqrt(sum(v * v for v in c)) - radius
        total += dev * dev
    ratio = muldiv(total, 1 << 32, len(samples) * radius * radius)
    if ratio is None:
        return ERROR_NONE
    return min(isqrt(ratio), ERROR_NONE)


def max_change(a: CalParams, b: CalParams, samples) -> int:
    worst = 0
    for p in samples:
        ca, cb = correct_model(a, p), correct_model(b, p)
        worst = max(worst, isqrt(sum((int(x) - int(y)) ** 2 for x, y in zip(ca, cb))))
    return worst


def _at_shift(entry: int, shift: int, target: int) -> int:
    return fx.round_shift(entry, target - shift) if target > shift else entry


def blend(cur: CalParams, new: CalParams, j: int) -> CalParams:
    """cur moved 2^-j of the way to new (matrix entries at the larger shift; shifts modulo
    16, as the correction reads them)."""
    s_cur, s_new = cur.shift & 15, new.shift & 15
    shift = max(s_cur, s_new)
    matrix = tuple(_at_shift(c, s_cur, shift) + fx.round_shift(_at_shift(n, s_new, shift) - _at_shift(c, s_cur, shift), j)
                   for c, n in zip(cur.matrix, new.matrix))
    offset = tuple(c + fx.round_shift(n - c, j) for c, n in zip(cur.offset, new.offset))
    return CalParams(shift=shift, method=new.method, offset=offset, matrix=matrix)


def models_to_try(st: OnlineState, bins: int) -> list[int]:
    return [m for m in (ELLIPSOID10, ELLIPSOID7, SPHERE) if m <= st.max_model and bins >= MODEL_BINS[m]]


def refit_model(st: OnlineState) -> OnlineReport:
    """lc_cal3d_online_refit (the state is updated in place)."""
    rep = OnlineReport(bins=len(st.filled))
    samples = buffered(st)
    st.fresh = set()
    params = None
    for model in models_to_try(st, rep.bins):
        status, params, rep.fit = finish_model(accumulate3d(samples), model, st.radius)
        rep.status = status
        if status == "OK":
            break
    if params is None:
        return rep
    rep.error_before = buffer_error(st.params, samples, st.radius) if st.calibrated else ERROR_NONE
    candidate, error = params, buffer_error(params, samples, st.radius)
    rep.change = max_change(st.params, candidate, samples) if st.calibrated else 0
    if st.calibrated and st.max_step > 0 and rep.change > st.max_step:
        for j in range(1, BLEND_STEPS + 1):
            step = blend(st.params, params, j)
            change = max_change(st.params, step, samples)
            if change <= st.max_step:
                candidate, error, rep.change, rep.step = step, buffer_error(step, samples, st.radius), change, j
                break
        else:
            return rep
    rep.error_after = error
    if st.calibrated and error >= rep.error_before:
        return rep
    st.params, st.error, st.calibrated = candidate, error, True
    rep.adopted = 2 if rep.step else 1
    return rep
