"""lc_frame.c at the values it compares against, bit for bit against its models
(design/frame.py): every kind code with every method code, the accelerometer's gain and
cross-axis limits exactly at their bounds and one beyond (each row, every shift), the
identity test at every shift, and the alignment in sensor axes for every sensor code.

Random structs (tests/design/test_frame.py) almost never sit on a limit: these draw there
(the mutation run's survivors, docs/mutation.md)."""
from __future__ import annotations

import itertools

import pytest

from compassgen.bindings.api import c_function_name, cal_params_struct
from compassgen.design.calibration.kernel import METHOD_CODES, METHOD_COUNT, STATUS, CalParams, identity_params
from compassgen.design.frame import (CROSS_BITS, KINDS, ROT_ONE, alignment_sensor_model, frame_check_model,
                                     is_identity_model)

pytestmark = pytest.mark.kernel("frame")

KIND_CODES = [0, 1, 2, 3, 4, 127, 255]
METHOD_CODES_TRIED = [*range(METHOD_COUNT + 2), 127, 255]


class RawFrame:
    def __init__(self, library):
        c = library.manifest["kernels"]["frame"]["c"]
        self.ffi, lib = library.ffi, library.lib
        self._check, self._sensor, self._identity = (getattr(lib, c_function_name(c[k]))
                                                     for k in ("check", "alignment_sensor", "is_identity"))
        self.params_type = library.manifest["kernels"]["calibration"]["c"]["params_type"]

    def check(self, p: CalParams, kind: int) -> int:
        return int(self._check(cal_params_struct(self.ffi, p), kind))

    def is_identity(self, p: CalParams) -> int:
        return int(self._identity(cal_params_struct(self.ffi, p)))

    def sensor(self, p: CalParams, sensor: int) -> tuple:
        size = self.ffi.sizeof(self.params_type)
        raw = self.ffi.new("uint8_t[]", size + 32)
        self.ffi.memmove(raw, b"\xa5" * (size + 32), size + 32)
        out = self.ffi.cast(f"{self.params_type} *", raw)
        self._sensor(cal_params_struct(self.ffi, p), sensor, out)
        assert bytes(self.ffi.buffer(raw + size, 32)) == b"\xa5" * 32, "wrote past its output struct"
        return (out.version, out.shift, out.method, tuple(out.offset), tuple(out.matrix), out.reserved, out.checksum)


@pytest.fixture(scope="module")
def frame(library):
    return RawFrame(library)


@pytest.fixture(scope="module")
def design(designs):
    return designs["frame"]


@pytest.fixture(scope="module")
def limits(library):
    """The manifest's thresholds of lc_frame.c: {name: values} (the constants its C compares
    against, tests/codegen/test_thresholds.py)."""
    return {k: v["values"] for k, v in library.manifest["kernels"]["frame"]["thresholds"].items()}


def _accel(design, diagonal=None, shift=6, cross=(0, 0, 0, 0, 0, 0), method="accel_six_position") -> CalParams:
    """An accelerometer struct: nominal gains unless `diagonal` is given, cross terms as given."""
    d = list(diagonal) if diagonal is not None else [round(design.nominal_gain * (1 << (15 - shift)))] * 3
    m = [d[0], cross[0], cross[1], cross[2], d[1], cross[3], cross[4], cross[5], d[2]]
    return CalParams(shift=shift, method=METHOD_CODES[method], offset=(256, -512, 1024), matrix=tuple(m))


def _structs(design):
    """One struct each kind accepts with its own method (identity, a magnetometer ellipse,
    a nominal accelerometer, a rotation)."""
    r = ROT_ONE
    return [identity_params(),
            CalParams(shift=3, method=2, offset=(-47518, -2598, 0), matrix=(26416, 420, 0, 420, 25202, 0, 0, 0, 25798)),
            _accel(design),
            CalParams(shift=1, method=METHOD_CODES["alignment"], offset=(0, 0, 0), matrix=(r, 0, 0, 0, r, 0, 0, 0, r))]


def test_every_kind_with_every_method_code(frame, design):
    for base, kind, method in itertools.product(_structs(design), KIND_CODES, METHOD_CODES_TRIED):
        p = CalParams(shift=base.shift, method=method, offset=base.offset, matrix=base.matrix)
        assert frame.check(p, kind) == STATUS[frame_check_model(design, p, kind)], (p, kind)


def _around(value: int) -> list[int]:
    return [value - 1, value, value + 1]


def test_accelerometer_gain_at_its_bounds(frame, design, limits):
    """For every shift, each row's diagonal at the largest value below, on and above each
    bound of d 2^shift (where the products come nearest it), and the sign edges."""
    nominal = _accel(design).matrix[0]
    for shift in range(16):
        step = 1 << shift
        near = set()
        for bound in limits["gain"]:
            near |= {bound // step - 1, bound // step, -(-bound // step), -(-bound // step) + 1}
        near |= {-32768, -1, 0, 1, 32767}
        for row, d in itertools.product(range(3), sorted(v for v in near if -32768 <= v <= 32767)):
            diagonal = [round(design.nominal_gain * (1 << (15 - shift)))] * 3 if shift <= 12 else [nominal] * 3
            diagonal = [min(v, 32767) for v in diagonal]
            diagonal[row] = d
            p = _accel(design, diagonal=diagonal, shift=shift)
            assert frame.check(p, KINDS["ACCEL"]) == STATUS[frame_check_model(design, p, "ACCEL")], (shift, row, d)


def test_accelerometer_cross_terms_at_their_bound(frame, design, limits):
    """Each off-diagonal term at the largest |m| within cross_q d / 2^16 of its row's d and
    one above, both signs, for every third diagonal the gain limits accept (shift 6), the
    other rows at the nominal gain (so that a term checked against another row's d would
    decide differently)."""
    shift = 6
    low, high = (-(-limits["gain"][0] // (1 << shift)), limits["gain"][1] >> shift)
    nominal = round(design.nominal_gain * (1 << (15 - shift)))
    for d in [*range(low, high + 1, 3), high]:
        for position, sign in itertools.product(range(6), (1, -1)):
            row = (0, 0, 1, 1, 2, 2)[position]
            diagonal = [nominal] * 3
            diagonal[row] = d
            limit = (design.cross_q * d) >> CROSS_BITS
            for m in (limit, limit + 1):
                cross = [0] * 6
                cross[position] = sign * m
                p = _accel(design, diagonal=diagonal, shift=shift, cross=cross)
                assert frame.check(p, KINDS["ACCEL"]) == STATUS[frame_check_model(design, p, "ACCEL")], (d, position, m)


def test_is_identity_at_every_shift(frame):
    """Every shift code (the identity's unit at each, each entry +-1, an all-zero matrix,
    which a unit computed beyond shift 15 could match), with and without an offset."""
    for shift in [*range(0, 18), 31, 32, 255]:
        one = min(1 << (15 - shift), 32767) if shift <= 15 else 1     # shift 0: not an identity anyway
        unit = (one, 0, 0, 0, one, 0, 0, 0, one)
        cases = [unit, (0,) * 9]
        for k, delta in itertools.product(range(9), (-1, 1)):
            cases.append(tuple(max(-32768, min(32767, v + delta)) if i == k else v for i, v in enumerate(unit)))
        for matrix in cases:
            for offset in ((0, 0, 0), (1, 0, 0), (0, -1, 0), (0, 0, 1)):
                p = CalParams(shift=shift, method=0, offset=offset, matrix=matrix)
                assert frame.is_identity(p) == int(is_identity_model(p)), (shift, matrix, offset)


def test_alignment_in_sensor_axes_for_every_sensor_code(frame, design):
    r = ROT_ONE
    matrices = [(r, 0, 0, 0, r, 0, 0, 0, r), (-32768, 32767, -1, 0, 1, 2, 3, 4, 5),
                (16000, -3000, 2000, 3100, 15900, -800, -1900, 1200, 16100)]
    for matrix, sensor, shift, method in itertools.product(matrices, (0, 1, 2, 3, 255), (0, 1, 15),
                                                           (0, METHOD_CODES["alignment"])):
        p = CalParams(shift=shift, method=method, offset=(7, -8, 9), matrix=matrix, reserved=1)
        want = alignment_sensor_model(design, p, "MAG" if sensor == KINDS["MAG"] else "ACCEL")
        got = frame.sensor(p, sensor)
        assert got == (want.version, want.shift, want.method, want.offset, want.matrix, want.reserved,
                       want.checksum), (matrix, sensor)


def _rotation(matrix) -> CalParams:
    return CalParams(shift=1, method=METHOD_CODES["alignment"], offset=(0, 0, 0), matrix=tuple(matrix))


def _orthogonality_edges() -> list[tuple[int, ...]]:
    """Near-identity matrices whose column products miss their target (2^28 on the
    diagonal, 0 off it) by exactly 2^15, 2^15 + 1 and a little less, each column and pair,
    every other product within its tolerance.

    With M = 2^14 I + K, K skew-symmetric (K10 = a, K20 = b, K21 = c), the squared column
    norms miss 2^28 by a^2 + b^2, a^2 + c^2, b^2 + c^2 and the column products are b c,
    -a c and a b: (128, 128, 0) puts column 0 exactly on +2^15. A diagonal of 2^14 + 1
    alone is +2^15 + 1. Below the target a norm can miss by -2^15 + 1 (a diagonal 2^14 - 1)
    but not by -2^15 within the trace's limit (2^28 - 2^15 is a sum of three squares only
    with a diagonal <= 16000) nor by -2^15 - 1 (7 mod 8: no sum of three squares), so the
    negative edges come from the off-diagonal products: 2^14 (e_ij + e_ji) + e_ki e_kj."""
    r = ROT_ONE

    def skew(a, b, c):
        return (r, -a, -b, a, r, -c, b, c, r)

    out = [skew(128, 128, 0), skew(128, 0, 128), skew(0, 128, 128), skew(127, 128, 0), skew(128, 128, 1)]
    for col, diag in itertools.product(range(3), (r + 1, r - 1)):
        m = [r, 0, 0, 0, r, 0, 0, 0, r]
        m[4 * col] = diag
        out.append(tuple(m))
    for i, j in itertools.combinations(range(3), 2):
        k = 3 - i - j
        for pair_sum, extra in itertools.product((2, -2, 3, -3), (-1, 0, 1)):
            m = [r, 0, 0, 0, r, 0, 0, 0, r]
            m[3 * j + i], m[3 * i + j] = pair_sum - 1, 1
            m[3 * k + i], m[3 * k + j] = (extra, 1) if extra else (0, 0)
            out.append(tuple(m))
    return out


def test_alignment_orthogonality_at_its_tolerance(frame, design):
    for matrix in _orthogonality_edges():
        p = _rotation(matrix)
        assert frame.check(p, KINDS["ALIGNMENT"]) == STATUS[frame_check_model(design, p, "ALIGNMENT")], matrix


def test_alignment_entries_at_their_clamp(frame, design, limits):
    """An entry at +-(2^14 + 1), one either side and at the int16 ends, in every place."""
    r = ROT_ONE
    edges = [v + d for v in limits["entry"] for d in (-1, 0, 1)] + [32767, -32768]
    for place, value in itertools.product(range(9), edges):
        m = [r, 0, 0, 0, r, 0, 0, 0, r]
        m[place] = value
        p = _rotation(m)
        assert frame.check(p, KINDS["ALIGNMENT"]) == STATUS[frame_check_model(design, p, "ALIGNMENT")], m


def test_alignment_offsets_one_axis_at_a_time(frame, design):
    """An alignment must have no offset: each axis alone at +-1 and at the int32 ends, the
    rotation otherwise the identity, and every shift code around 1."""
    r = ROT_ONE
    for axis, value, shift in itertools.product(range(3), (1, -1, 2**23, -(2**23)), (0, 1, 2)):
        offset = [0, 0, 0]
        offset[axis] = value
        p = CalParams(shift=shift, method=METHOD_CODES["alignment"], offset=tuple(offset),
                      matrix=(r, 0, 0, 0, r, 0, 0, 0, r))
        assert frame.check(p, KINDS["ALIGNMENT"]) == STATUS[frame_check_model(design, p, "ALIGNMENT")], (axis, value)


def test_alignment_trace_at_its_limit(frame, design, limits):
    """Quantised rotations (seeded random axes, angles near the limit) whose trace is the
    limit, one below and one above: each found and checked against the model."""
    import numpy as np
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(8)
    limit = design.accel.max_alignment_deg
    wanted = {limits["trace"][0] + d for d in (-1, 0, 1)}
    seen = set()
    for _ in range(20_000):
        axis = rng.normal(size=3)
        angle = np.radians(limit + rng.uniform(-0.05, 0.05))
        R = Rotation.from_rotvec(axis / np.linalg.norm(axis) * angle).as_matrix()
        p = _rotation(int(v) for v in np.floor(R.ravel() * ROT_ONE + 0.5))
        trace = p.matrix[0] + p.matrix[4] + p.matrix[8]
        if trace in wanted:
            assert frame.check(p, KINDS["ALIGNMENT"]) == STATUS[frame_check_model(design, p, "ALIGNMENT")], p
            seen.add(trace)
            if seen == wanted:
                break
    assert seen == wanted
