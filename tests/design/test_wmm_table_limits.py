"""The WMM table lookup at its limits: the cell arithmetic (lc_wmm_table.c's static wrap,
clamp, blend, plain and angle), called directly by a harness that includes the library's
source, against the model's interpolation (design/declination.py interpolate_cell) and the
documented rules; and the lookup's outputs written in full over any memory.

The thesis table never needs its wraps: no cell's corners are 180 degrees apart, and no
blend crosses +-180 degrees (the declination stays within +-77 degrees there). A table
reaching nearer the magnetic poles does, so the wraps are tested here on corner values
that straddle +-180 degrees, and at each bound of their documented input range."""
from __future__ import annotations

import subprocess

import numpy as np
import pytest

from compassgen.bindings.api import c_function_name
from compassgen.design.declination import WEIGHT_BITS, interpolate_cell, wmm_table_oracle
from tests.helpers import ctools

pytestmark = pytest.mark.kernel("wmm_table")

ONE = 1 << WEIGHT_BITS
WEIGHTS = (0, 1, 2, ONE // 2 - 1, ONE // 2, ONE // 2 + 1, ONE - 1, ONE)

HARNESS = r"""
#include <stdio.h>
#include "lc_wmm_table.c"

int main(void)
{
    char op;
    long v[8];
    while (scanf(" %c %ld %ld %ld %ld %ld %ld %ld %ld", &op, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                 &v[6], &v[7]) == 9) {
        long r = 0;
        if (op == 'W') {
            r = (long)lc_wmm_table_wrap((int32_t)v[0]);
        } else if (op == 'C') {
            r = (long)lc_wmm_table_clamp((int32_t)v[0], (int32_t)v[1], (int32_t)v[2]);
        } else if (op == 'B') {
            r = (long)lc_wmm_table_blend((int32_t)v[0], (int32_t)v[1], (int32_t)v[2], (int32_t)v[3],
                                         (int32_t)v[4], (int32_t)v[5]);
        } else if (op == 'P') {
            r = (long)lc_wmm_table_plain((int32_t)v[0], (int32_t)v[1], (int32_t)v[2], (int32_t)v[3],
                                         (int32_t)v[4], (int32_t)v[5], (int32_t)v[6], (int32_t)v[7]);
        } else {
            const int16_t t[4] = { (int16_t)v[0], (int16_t)v[1], (int16_t)v[2], (int16_t)v[3] };
            r = (long)lc_wmm_table_angle(t, 0u, 1u, 2u, 3u, (int32_t)v[4], (int32_t)v[5]);
        }
        printf("%ld\n", r);
    }
    return 0;
}
"""


@pytest.fixture(scope="module")
def cells(library_dir, tmp_path_factory):
    """run(cases) -> the harness's results: cases are (op, up to 8 ints)."""
    cc = ctools.require_tool("gcc")
    folder = tmp_path_factory.mktemp("wmm_cells")
    (folder / "main.c").write_text(HARNESS)
    exe = folder / "cells"
    flags = [f for f in ctools.WARN_FLAGS if f != "-Wmissing-prototypes"]
    build = subprocess.run([cc, *flags, "-O2", f"-I{library_dir / 'include'}", f"-I{library_dir / 'src'}",
                            str(folder / "main.c"), "-o", str(exe)], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr

    def run(cases):
        lines = "".join(f"{op} " + " ".join(str(int(v)) for v in (list(args) + [0] * 8)[:8]) + "\n"
                        for op, *args in cases)
        out = subprocess.run([str(exe)], input=lines, capture_output=True, text=True, check=True).stdout.split()
        assert len(out) == len(cases)
        return [int(x) for x in out]
    return run


def wrap16(d: int) -> int:
    return (d + 32768) % 65536 - 32768


def test_wrap_over_its_whole_documented_range(cells):
    """d in [-98303, 98303] wrapped into [-32768, 32767]: each bound of each branch, +-1."""
    edges = [e + k for e in (-98303, -65536, -32768, 0, 32767, 65535, 98303) for k in (-1, 0, 1)]
    d = sorted({x for x in edges if -98303 <= x <= 98303} | set(range(-98303, 98304, 997)))
    assert cells([("W", x) for x in d]) == [wrap16(x) for x in d]


def test_clamp_at_and_around_both_bounds(cells):
    cases = [(v, lo, hi) for lo, hi in ((-16384, 16384), (0, 65535), (-5, -5))
             for v in (lo - 1, lo, lo + 1, hi - 1, hi, hi + 1, (lo + hi) // 2, -2**31, 2**31 - 1)]
    assert cells([("C", *c) for c in cases]) == [min(max(v, lo), hi) for v, lo, hi in cases]


def corner_cases(limit: int, rng) -> list[tuple[int, int, int]]:
    """Corner differences at the bounds of their range, one sign each way, and random ones."""
    picks = [(limit, limit, limit), (-limit, -limit, -limit), (limit, -limit, limit), (-limit, limit, -limit),
             (1, -1, 0), (limit - 1, 1 - limit, 0)]
    return picks + [tuple(int(x) for x in rng.integers(-limit, limit + 1, 3)) for _ in range(40)]


@pytest.mark.parametrize("limit", [32767, 65535])
def test_blend_is_the_model_s_interpolation(cells, limit):
    """The blend of differences within +-limit at every weight pair: the model's value,
    within +-limit (the clamp states the bound; nothing reaches beyond it)."""
    rng = np.random.default_rng(limit)
    cases = [(d01, d10, d11, wx, wy, limit) for d01, d10, d11 in corner_cases(limit, rng)
             for wx in WEIGHTS for wy in WEIGHTS]
    want = [int(interpolate_cell([0, d01, d10, d11], (0, 1, 2, 3), wx, wy, wrap=False))
            for d01, d10, d11, wx, wy, _ in cases]
    assert all(abs(w) <= limit for w in want)
    assert cells([("B", *c) for c in cases]) == want


def test_plain_channels_interpolate_and_stay_within_their_range(cells):
    """Inclination-like [-16384, 16384] and field-like [0, 65535] corners, at their ends."""
    rng = np.random.default_rng(3)
    cases = []
    for lo, hi in ((-16384, 16384), (0, 65535)):
        corners = [(lo, lo, lo, lo), (hi, hi, hi, hi), (lo, hi, lo, hi), (hi, lo, lo, hi), (lo, hi, hi, lo)]
        corners += [tuple(int(x) for x in rng.integers(lo, hi + 1, 4)) for _ in range(30)]
        cases += [(*v, wx, wy, lo, hi) for v in corners for wx in WEIGHTS for wy in WEIGHTS]
    want = [int(interpolate_cell(c[:4], (0, 1, 2, 3), c[4], c[5], wrap=False)) for c in cases]
    assert all(c[6] <= w <= c[7] for c, w in zip(cases, want))
    assert cells([("P", *c) for c in cases]) == want


def test_declination_cells_across_180_degrees(cells):
    """Corner values on both sides of +-180 degrees (int16 wraps there): the differences
    and the blended result are taken the short way round, as the model does."""
    rng = np.random.default_rng(180)
    corners = [(32767, -32768, 32767, -32768), (-32768, 32767, -32768, 32767), (32000, -32000, 31000, -31500),
               (-30000, 30000, 31000, -32000), (32767, 32767, -32768, -32768), (0, 32767, -32768, 0),
               (16384, -16384, -16384, 16384)]
    corners += [tuple(int(x) for x in rng.integers(-32768, 32768, 4)) for _ in range(40)]
    cases = [(*t, wx, wy) for t in corners for wx in WEIGHTS for wy in WEIGHTS]
    want = [int(interpolate_cell(c[:4], (0, 1, 2, 3), c[4], c[5], wrap=True)) for c in cases]
    assert cells([("A", *c) for c in cases]) == want


def lookups_over(library, lat, lon, fill: int) -> tuple[list[dict], list[int]]:
    """The scalar lookup of each position into a result struct filled with `fill` bytes
    before: every field, and the status it returned."""
    ffi, entry = library.ffi, library.manifest["kernels"]["wmm_table"]["c"]
    lookup = getattr(library.lib, c_function_name(entry["lookup"]))
    out, returned = [], []
    for y, x in zip(lat, lon):
        result = ffi.new(f"{entry['result_type']} *")
        ffi.memmove(result, bytes([fill]) * ffi.sizeof(entry["result_type"]), ffi.sizeof(entry["result_type"]))
        returned.append(int(lookup(int(y), int(x), result)))
        out.append({f: int(getattr(result, f)) for f in ("declination", "inclination", "field_nt", "error_cdeg",
                                                          "status")})
    return out, returned


@pytest.mark.parametrize("fill", [0x00, 0xA5, 0xFF])
def test_every_output_field_is_written_whatever_the_memory_held(library, designs, fill):
    """Outside the table (polar caps, beyond +-90 / +-180 degrees) every field is 0 and the
    status OUTSIDE; inside, every field is the model's: nothing is left from before."""
    table = designs.wmm_table
    south, north = table.south_mdeg * 10_000, table.north_mdeg * 10_000
    lat = [south - 10_000, north + 10_000, -900_000_000, 900_000_000, 900_000_001, -900_000_001, -2**31,
           2**31 - 1, 0, 0, 0, south, north, 0, 123_456_789]
    lon = [0, 0, 0, 0, 0, 0, 0, 0, 1_800_000_001, -1_800_000_001, -2**31, 1_800_000_000, -1_800_000_000, 0,
           -987_654_321]
    got, returned = lookups_over(library, lat, lon, fill)
    want = wmm_table_oracle(table, np.array(lat), np.array(lon))
    for i, fields in enumerate(got):
        assert fields == {k: int(want[k][i]) for k in fields}, (lat[i], lon[i])
        assert returned[i] == fields["status"]
    assert [f["status"] for f in got] == [1] * 11 + [0] * 4


def test_positions_beside_each_millidegree_step(library, designs):
    """The lookup truncates positions to millidegrees: at remainders 0, 1, 9 998 and 9 999
    (1e-7 degree units) either side of a step, over random cells, the C equals the model."""
    table = designs.wmm_table
    rng = np.random.default_rng(9999)
    lat_mdeg = rng.integers(table.south_mdeg, table.north_mdeg, 400)
    lon_mdeg = rng.integers(-180_000, 180_000, 400)
    rest = np.array([0, 1, 9_998, 9_999])
    lat = (lat_mdeg[:, None] * 10_000 + rest[None, :]).ravel()
    lon = (lon_mdeg[:, None] * 10_000 + rest[None, :]).ravel()
    for a, b in ((lat, np.repeat(lon_mdeg * 10_000, 4)), (np.repeat(lat_mdeg * 10_000, 4), lon)):
        got, want = library.wmm_table.lookup(a, b), wmm_table_oracle(table, a, b)
        for k in want:
            assert np.array_equal(got[k].astype(np.int64), np.asarray(want[k], dtype=np.int64)), k


def test_180_degrees_east_is_180_degrees_west(library, designs):
    """At 2 000 latitudes over the table (rows and between them), the lookups at +180 and
    -180 degrees are the same in every field, and the model's."""
    table = designs.wmm_table
    lat = np.random.default_rng(180).integers(table.south_mdeg * 10_000, table.north_mdeg * 10_000, 2000)
    lat = np.r_[lat, np.arange(table.south_mdeg, table.north_mdeg + 1, table.spacing_mdeg) * 10_000]
    east = library.wmm_table.lookup(lat, np.full_like(lat, 1_800_000_000))
    west = library.wmm_table.lookup(lat, np.full_like(lat, -1_800_000_000))
    want = wmm_table_oracle(table, lat, np.full_like(lat, -1_800_000_000))
    for k in want:
        assert np.array_equal(east[k], west[k]), k
        assert np.array_equal(west[k].astype(np.int64), np.asarray(want[k], dtype=np.int64)), k


def test_valid_on_each_day_at_and_beside_both_ends(library, designs):
    """valid_on(milliyears) is 1 from the first to the last stated milliyear, both included
    (the design's validity, rounded to 1/1000 year), 0 one step beyond either end."""
    table = designs.wmm_table
    valid_on = getattr(library.lib, c_function_name(library.manifest["kernels"]["wmm_table"]["c"]["valid_on"]))
    first, last = round(table.valid_from * 1000), round(table.valid_until * 1000)
    for m in (0, first - 1, first, first + 1, (first + last) // 2, last - 1, last, last + 1, 2**32 - 1):
        assert valid_on(m) == int(first <= m <= last), m
