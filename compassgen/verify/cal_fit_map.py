"""The static conic -> params step of the ellipse fit, <prefix>_cal_fit_map, called directly:
compassgen/verify/csrc/cal_fit_map.c includes the library's lc_cal_fit.c whole and exports
one wrapper, compiled with the library's lc_cal_num.c and lc_cal.c (cached by content). The
tests (tests/design/calibration/test_cal_fit_limits.py) and the equivalence checks
(verify/equivalents.py) feed it conics no set of int16 samples is steered onto."""
from __future__ import annotations

import ctypes
import hashlib
from pathlib import Path

from ..design.calibration.kernel import STATUS, CalParams
from .harness import HARNESS_DIR, compile_shared

FIT_MAP_HARNESS = HARNESS_DIR / "cal_fit_map.c"


class FitMapHarness:
    """lc_cal_fit_map of the library in library_dir (prefix lc: the harness names its file)."""

    def __init__(self, library_dir: Path, cc: str = "gcc", build_dir: Path | None = None):
        src = Path(library_dir) / "src"
        # the cache key hashes the sources compiled, not the included file: name its content
        included = hashlib.sha256((src / "lc_cal_fit.c").read_bytes()).hexdigest()[:16]
        self.lib = compile_shared("cal_fit_map", FIT_MAP_HARNESS, [f"-I{src}", f"-DLC_FIT_SOURCE_{included}"],
                                  [src / "lc_cal_num.c", src / "lc_cal.c"], Path(library_dir), build_dir, cc)
        self.lib.lc_test_fit_map.restype = ctypes.c_int

    def raw(self, conic, box, zrange: int, sum_z: int, count: int, z_offset: int, radius: int) -> tuple[int, list]:
        """The status and the params struct's 16 values (version, shift, method, offset[3],
        matrix[9], checksum; all 0 unless written)."""
        out = (ctypes.c_int64 * 16)()
        status = self.lib.lc_test_fit_map((ctypes.c_int64 * 5)(*conic), (ctypes.c_int32 * 6)(*box),
                                          ctypes.c_int64(zrange), ctypes.c_int64(sum_z), ctypes.c_uint32(count),
                                          ctypes.c_int32(z_offset), ctypes.c_uint32(radius), out)
        return status, list(out)

    def __call__(self, conic, box, zrange: int, sum_z: int, count: int, z_offset: int, radius: int):
        """(status, CalParams or None); params must be written exactly on OK, sealed."""
        status, v = self.raw(conic, box, zrange, sum_z, count, z_offset, radius)
        if status != STATUS["OK"]:
            if v != [0] * 16:
                raise AssertionError("params written on a refusal")
            return status, None
        p = CalParams(shift=v[1], method=v[2], offset=tuple(v[3:6]), matrix=tuple(v[6:15]), version=v[0])
        if v[15] != p.checksum:
            raise AssertionError("params not sealed")
        return status, p
