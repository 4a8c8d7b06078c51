"""The compass step (libcompass/src/lc_compass.c) where random inputs do not reach: the
tilt check at its limit, the calibration check done only when the checksum field changes,
and the held true heading with an odd declination; bit for bit against the whole step's
model (compassgen.kernels.compass_oracle) or the calibration's (correct_model).

The check compares d_z^2 2^16 with round(cos^2(max tilt) 2^16) |d|^2 in integers; random
and hand-picked attitudes never come within 2^-16 of the limit, so a constant of either
side changed by one (the mutation run's survivors, docs/mutation.md) went unseen. Here the
down vectors (0, y, z) solve z^2 - 3 y^2 = k for small k (Pell-type pairs), tilted from
the vertical by 30 deg (the thesis spec's max_tilt_deg, cos^2 = 3/4) to within
|k| / (4 y^2): just inside (k = 1) and just beyond (k = -2), on each horizontal axis."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compassgen.design.calibration.kernel import correct_model, identity_params
from compassgen.design.compass import evaluated_steps
from compassgen.kernels import compass_oracle

pytestmark = pytest.mark.kernel("compass")

FIELDS = ("mag_filtered", "accel_filtered", "mag_corrected", "accel_corrected", "magnetic", "pitch", "roll",
          "status", "step_status")


def pell_pairs(k: int, limit: int = 32767) -> list[tuple[int, int]]:
    """(y, z) with z^2 - 3 y^2 = k, 100 <= y and z <= limit (searched, then checked)."""
    pairs = []
    for y in range(100, limit):
        z = int(round(np.sqrt(3 * y * y + k)))
        if z <= limit and z * z - 3 * y * y == k:
            pairs.append((y, z))
    return pairs


def test_the_thesis_limit_is_30_degrees(designs):
    assert designs.compass.max_tilt_deg == 30.0 and designs.compass.tilt_cos2_q16 == 49152


@pytest.mark.parametrize("k", [1, -2])
def test_tilt_at_its_limit_equals_the_model(library, designs, k):
    """Each attitude held for the filters' length and more (a constant vector passes the
    median-average unchanged), the field level: the status (TILT or not) and every output
    equal the model's, and the two sides of the limit are told apart."""
    pairs = pell_pairs(k)
    assert len(pairs) >= 3, pairs
    tilted = []
    c = library.compass
    for y, z in pairs:
        for axis in (0, 1):
            down = [0, 0, z]
            down[axis] = y
            acc = np.tile(-np.array(down), (40, 1))
            mag = np.tile([3547, -2048, 7094], (40, 1))
            c.reset()
            got = c.process(mag, acc)
            want = compass_oracle(designs, mag, acc, identity_params())
            for key in FIELDS:
                assert np.array_equal(np.asarray(got[key], np.int64), np.asarray(want[key], np.int64)), (y, z, key)
            tilted.append(bool(got["step_status"][-1] & c.status_bits["TILT"]))
    assert tilted == [k < 0] * len(tilted)


def test_the_calibration_is_checked_only_when_its_checksum_field_changes(library):
    """The header: the struct is checked on first use and again whenever its checksum field
    changes (the CRC is not recomputed every step). A sealed struct, then the same checksum
    over an edited matrix: still applied as it now is (no re-check, no CAL_INVALID); then
    a wrong checksum: refused; then the edit sealed: applied. Judged on the evaluating steps
    (the others repeat the last evaluated output)."""
    c = library.compass
    invalid = c.status_bits["CAL_INVALID"]
    sealed = dataclasses.replace(identity_params(), offset=(100 * 256, -50 * 256, 0), shift=2,
                                 matrix=(8192, 0, 0, 0, 8192, 0, 0, 0, 8192))
    edited = dataclasses.replace(sealed, matrix=(9000, 100, 0, 0, 8000, 0, 0, 0, 8192))
    rng = np.random.default_rng(43)
    mag = rng.integers(-12000, 12000, (30, 3)).astype(np.int16)
    acc = np.tile(np.array([0, 0, -8192], np.int16), (30, 1))
    evaluating = evaluated_steps(4 * 30, c.period).reshape(4, 30)

    def run(k, params, checksum=None):
        out = c.process(mag, acc, params, checksum=checksum)
        return {key: np.asarray(value)[evaluating[k]] for key, value in out.items()}
    c.reset()
    first = run(0, sealed)
    assert not np.any(first["step_status"] & invalid)
    assert np.array_equal(first["mag_corrected"], correct_model(sealed, first["mag_filtered"]))
    checksum = c.cal_struct(sealed).checksum
    kept = run(1, edited, checksum=checksum)
    assert not np.any(kept["step_status"] & invalid)
    assert np.array_equal(kept["mag_corrected"], correct_model(edited, kept["mag_filtered"]))
    refused = run(2, edited, checksum=checksum ^ 1)
    assert np.all(refused["step_status"] & invalid) and np.array_equal(refused["mag_corrected"],
                                                                       refused["mag_filtered"])
    resealed = run(3, edited)
    assert not np.any(resealed["step_status"] & invalid)
    assert np.array_equal(resealed["mag_corrected"], correct_model(edited, resealed["mag_filtered"]))


@pytest.mark.parametrize("declination", [1001, -3001, 32767, -32768])
def test_held_true_heading_with_an_odd_declination(library, designs, declination):
    """During a hold the step writes the held magnetic heading and adds the declination in
    use to it: with odd and extreme declinations set, every output equals the model's."""
    n = 1000
    mag = np.tile(np.array([3547, -2048, 7094], np.int16), (n, 1))
    mag[300:700] = np.round(mag[300:700] * 1.25).astype(np.int16)
    acc = np.tile(np.array([0, 0, -8192], np.int16), (n, 1))
    heading = library.heading
    spec_declination = heading.declination
    try:
        heading.declination = declination
        c = library.compass
        c.reset()
        got = c.process(mag, acc)
        want = compass_oracle(designs, mag, acc, identity_params(), declination_lsb=declination)
    finally:
        heading.declination = spec_declination
    for key in FIELDS + ("true_heading",):
        assert np.array_equal(np.asarray(got[key], np.int64), np.asarray(want[key], np.int64)), key
    assert np.any(got["step_status"] & c.status_bits["HELD"])


def test_a_second_disturbance_gets_the_whole_hold_again(library, designs):
    """A short disturbance, a trusted stretch, then one longer than the hold: the trusted
    steps restart the hold count, so the second hold lasts hold_samples (the model's), not
    what the first left of it. The hold counts evaluations, one a block: in steps, times the
    period."""
    hold = designs.disturbance.hold_samples * designs.compass.period
    first, gap, second = 300, 500, hold + 300
    n = 300 + first + gap + second + 200
    mag = np.tile(np.array([3547, -2048, 7094], np.int16), (n, 1))
    for start, length in ((300, first), (300 + first + gap, second)):
        mag[start:start + length] = np.round(mag[start:start + length] * 1.25).astype(np.int16)
    acc = np.tile(np.array([0, 0, -8192], np.int16), (n, 1))
    c = library.compass
    c.reset()
    got = c.process(mag, acc)
    want = compass_oracle(designs, mag, acc, identity_params())
    for key in FIELDS + ("true_heading",):
        assert np.array_equal(np.asarray(got[key], np.int64), np.asarray(want[key], np.int64)), key
    held = (got["step_status"] & c.status_bits["HELD"]) != 0
    assert held[300 + first + gap:].sum() == hold


@pytest.mark.parametrize("sensor", [0, 1], ids=["mag", "accel"])
def test_the_step_evaluates_whenever_a_chain_has_a_new_output_also_out_of_phase(library, sensor):
    """The block chain: a step evaluates when any axis's filter output is new (the header's
    evaluation rule), not only one sensor's. One sensor's filter states (the state's first
    two members, as lc_compass.h declares) are replaced by their bytes from 13 steps after
    init while the rest is 15 steps after init, as a corrupted state could put them: two
    samples out of phase. At every step where that sensor's filters complete a block the
    output shows their new value, the one the standalone filter gives from the same bytes."""
    c = library.compass
    assert c.period > 1, "the thesis spec's chains are block filters"
    ffi, lib, prefix = library.ffi, library.lib, library.manifest["prefix"]
    filter_type = f"{prefix}_median_average_block_state_t"
    header = (library.directory / "include" / f"{prefix}_compass.h").read_text()
    assert (f"typedef struct {{\n    {filter_type} mag_median_average_block[3];\n"
            f"    {filter_type} accel_median_average_block[3];") in header
    size = ffi.sizeof(filter_type)
    first, last = 3 * size * sensor, 3 * size * (sensor + 1)
    step = getattr(lib, f"{prefix}_median_average_block_step")
    rng = np.random.default_rng(5)
    n = 60
    samples = rng.integers(-8000, 8000, (15 + n, 3)).astype(np.int16)
    others = np.tile(np.array([0, 0, -8192], np.int16), (15 + n, 1))
    mag, acc = (samples, others) if sensor == 0 else (others + samples // 8, samples)
    c.reset()
    c.process(mag[:13], acc[:13])
    moved = bytes(ffi.buffer(c.state)[first:last])
    c.reset()
    c.process(mag[:15], acc[:15])
    ffi.buffer(c.state)[first:last] = moved
    filters = [ffi.new(f"{filter_type} *") for _ in range(3)]
    for axis, copy in enumerate(filters):
        ffi.memmove(copy, moved[axis * size:(axis + 1) * size], size)
    out = c.process(mag[15:], acc[15:])
    moved_new = evaluated_steps(13 + n, c.period)[13:]          # the moved filters' phase
    assert np.any(moved_new & ~evaluated_steps(15 + n, c.period)[15:])
    inputs, outputs = (mag, out["mag_filtered"]) if sensor == 0 else (acc, out["accel_filtered"])
    for i in range(n):
        values = [int(step(filters[axis], int(inputs[15 + i, axis]))) for axis in range(3)]
        if moved_new[i]:
            assert [int(v) for v in outputs[i]] == values, i


def test_every_step_returns_its_status_word(library, designs):
    """<prefix>_compass_step returns out->status on every step, the evaluating ones and the
    ones that repeat the last output (the binding's process reads out->status): a device
    tilted beyond the limit, so the word after settling is TILT, not OK."""
    c = library.compass
    ffi, lib, prefix = library.ffi, library.lib, library.manifest["prefix"]
    n = 80
    mag = np.tile(np.array([3547, -2048, 7094], np.int16), (n, 1))
    acc = np.tile(np.array([0, 5000, -6000], np.int16), (n, 1))          # 40 deg of roll
    c.reset()
    want = np.asarray(c.process(mag, acc)["step_status"])
    assert np.all(want[designs.compass.settle_samples:] == c.status_bits["TILT"])
    c.reset()
    cal, out = c.cal_struct(), ffi.new(f"{prefix}_compass_output_t *")
    for i in range(n):
        got = getattr(lib, f"{prefix}_compass_step")(c.state, cal, ffi.new("int16_t[3]", [int(v) for v in mag[i]]),
                                                     ffi.new("int16_t[3]", [int(v) for v in acc[i]]), out)
        assert got == out.status == want[i], i
