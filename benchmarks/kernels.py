"""What is measured: our kernels (read from libcompass/manifest.json) and CMSIS-DSP's.

One adapter class per way of calling a kernel; families.py says which adapter
measures which manifest kind.  Our adapters are built from a manifest entry
(``for_kernel``); a CMSIS-DSP adapter is built beside our kernel from the same design
(``beside``: the same Q15 taps for the FIR, the float sections for the biquads, the same
(y, x) pairs for atan2).

A measurement runs one call on the emulated core: ``block`` samples through the block
function (``process(..., block)`` / ``arm_*(..., block)``) after a warm-up of 64 samples
through the same function in calls of ``block`` samples (uncounted), so the state is
not zero.  Per-sample figures are (call total) / block; block 1 is one call of one
sample, call overhead included.  Every run's outputs are checked against a host
reference, so a figure never comes from code that computed something else.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

INT16_MIN, INT16_MAX = -32768, 32767
WARMUP = 64
SEED = 20240611
CMSIS_BIQUAD_POST_SHIFT = 1      # Q14 coefficients, as a CMSIS user builds them (see tests/)
CMSIS_Q31_POST_SHIFT = 1         # Q30 coefficients, as our q31 structure holds them
Q31_INPUT_SHIFT = 16             # our int16 input, scaled to q31 for the q31 functions


def test_signal(n: int, seed: int = SEED) -> np.ndarray:
    """Deterministic full-scale int16 input (uniform random): exercises saturation paths."""
    return np.random.default_rng(seed).integers(INT16_MIN, INT16_MAX + 1, n).astype(np.int16)


def atan2_points(n: int = 64, seed: int = SEED) -> list[tuple[int, int]]:
    """(y, x) pairs: angles spread over the circle, radii from 300 to 32000, axes included."""
    rng = np.random.default_rng(seed)
    pts = [(0, 20000), (20000, 0), (0, -20000), (-20000, 0)]
    for k in range(n - len(pts)):
        ang = 2 * math.pi * (k + rng.random()) / (n - len(pts)) - math.pi
        r = 300 + (32000 - 300) * rng.random()
        pts.append((int(round(r * math.sin(ang))), int(round(r * math.cos(ang)))))
    return pts


# --- host references (bit-exact models of what the emulated code must output) ---------

def _wrap32(v: int) -> int:
    return ((int(v) + (1 << 31)) & 0xFFFFFFFF) - (1 << 31)


def _sat16(v: int) -> int:
    return max(INT16_MIN, min(INT16_MAX, int(v)))


def ref_cmsis_fir(taps, x) -> np.ndarray:
    """arm_fir_q15 / arm_fir_fast_q15 for inputs whose sums fit in 32 bits: sat16(floor(acc/2^15))."""
    acc = np.convolve(np.asarray(x, dtype=np.int64), np.asarray(taps, dtype=np.int64))[: len(x)]
    return np.clip(acc >> 15, INT16_MIN, INT16_MAX).astype(np.int16)


def ref_cmsis_biquad(coeffs, post_shift: int, x, fast: bool) -> np.ndarray:
    """arm_biquad_cascade_df1[_fast]_q15: per stage {b0, 0, b1, b2, a1, a2} (a negated);
    q63 accumulator, or a wrapping q31 one for the fast variant; floor, saturate."""
    shift = 15 - post_shift
    sig = [int(v) for v in x]
    c = np.asarray(coeffs, dtype=np.int64).reshape(-1, 6)
    for b0, _z, b1, b2, a1, a2 in c.tolist():
        x1 = x2 = y1 = y2 = 0
        out = []
        for xn in sig:
            acc = b0 * xn + b1 * x1 + b2 * x2 + a1 * y1 + a2 * y2
            if fast:
                acc = _wrap32(acc)
            yn = _sat16(_wrap32(acc >> shift))
            x2, x1, y2, y1 = x1, xn, y1, yn
            out.append(yn)
        sig = out
    return np.asarray(sig, dtype=np.int16)


def cmsis_biquad_coeffs(sos, post_shift: int = CMSIS_BIQUAD_POST_SHIFT) -> list[int]:
    """Float sos -> CMSIS {b0, 0, b1, b2, -a1, -a2} per stage, Q(15 - postShift), rounded and
    saturated as arm_float_to_q15 would (b1 = 2.0 of a 1-2-1 numerator saturates in Q14)."""
    out = []
    for b0, b1, b2, a0, a1, a2 in sos:
        vals = np.round(np.array([b0, b1, b2, -a1 / a0, -a2 / a0]) * 2.0 ** (15 - post_shift))
        b0i, b1i, b2i, a1i, a2i = (int(v) for v in np.clip(vals, INT16_MIN, INT16_MAX))
        out += [b0i, 0, b1i, b2i, a1i, a2i]
    return out


def _wrap64(v: int) -> int:
    return ((int(v) + (1 << 63)) & ((1 << 64) - 1)) - (1 << 63)


def mult32x64(y: int, a: int) -> int:
    """CMSIS mult32x64 (Include/dsp/none.h): (low 32 bits of y, unsigned) * a >> 32 + high * a."""
    return (((y & 0xFFFFFFFF) * a) >> 32) + ((y >> 32) * a)


def ref_cmsis_biquad_q31(coeffs, post_shift: int, x, wide: bool) -> np.ndarray:
    """arm_biquad_cascade_df1_q31 (wide=False: int32 states) / arm_biquad_cas_df1_32x64_q31
    (wide: the output states kept as q63 = acc << (postShift + 1)): per stage {b0, b1, b2,
    a1, a2} (a negated), q63 accumulator, output bits acc >> (31 - postShift), no saturation."""
    shift = 31 - post_shift
    sig = [int(v) for v in x]
    for b0, b1, b2, a1, a2 in np.asarray(coeffs, dtype=np.int64).reshape(-1, 5).tolist():
        x1 = x2 = y1 = y2 = 0
        out = []
        for xn in sig:
            if wide:
                acc = _wrap64(b0 * xn + b1 * x1 + b2 * x2 + mult32x64(y1, a1) + mult32x64(y2, a2))
                y2, y1 = y1, _wrap64(acc << (post_shift + 1))
            else:
                acc = _wrap64(b0 * xn + b1 * x1 + b2 * x2 + a1 * y1 + a2 * y2)
                y2, y1 = y1, _wrap32(acc >> shift)
            x2, x1 = x1, xn
            out.append(_wrap32(acc >> shift))
        sig = out
    return np.asarray(sig, dtype=np.int64)


def cmsis_biquad_coeffs_q31(sos, post_shift: int = CMSIS_Q31_POST_SHIFT) -> list[int]:
    """Float sos -> CMSIS q31 {b0, b1, b2, -a1, -a2} per stage, Q(31 - postShift), rounded, saturated."""
    out = []
    for b0, b1, b2, a0, a1, a2 in sos:
        vals = np.round(np.array([b0, b1, b2, -a1 / a0, -a2 / a0]) * 2.0 ** (31 - post_shift))
        out += [int(v) for v in np.clip(vals, -(1 << 31), (1 << 31) - 1)]
    return out


class HostReference:
    """Our kernels compiled for the host through bindings/ (cffi): the emulated output of
    every run must equal it bit for bit."""

    def __init__(self, library_dir):
        self.library_dir = library_dir
        self._lib = None
        self.error = None

    def __call__(self, name: str, x) -> np.ndarray | None:
        if self._lib is None and self.error is None:
            try:
                from compassgen.pipeline import load_library
                self._lib = load_library(self.library_dir)
            except Exception as exc:  # no host compiler / cffi: reported, not hidden
                self.error = f"{type(exc).__name__}: {exc}"
        if self._lib is None or name not in self._lib.kernels:
            return None
        k = self._lib[name]
        k.reset()
        return k.process(np.asarray(x, dtype=np.int16))


# --- the adapters ------------------------------------------------------------------------

@dataclass
class Run:
    instructions: int
    lo: int
    hi: int
    samples: int
    by_rule: dict = field(default_factory=dict)
    verified: bool | None = None
    note: str = ""


def _cost(result) -> tuple:
    return result.cost.instructions, result.cost.lo, result.cost.hi, result.cost.by_rule


def _accumulate(total: list, rules: dict, result) -> None:
    """Add one call's cost to the running [instructions, lo, hi] and per-rule totals."""
    ins, lo, hi, rr = _cost(result)
    total[0], total[1], total[2] = total[0] + ins, total[1] + lo, total[2] + hi
    for k, (a, b) in rr.items():
        c0, c1 = rules.get(k, (0, 0))
        rules[k] = (c0 + a, c1 + b)


def _fn_name(signature: str) -> str:
    return signature.split("(")[0].split()[-1].lstrip("*")


def _warm_up(m, func: str, handle: int, x, block: int) -> tuple[int, int]:
    """Copy x into the emulator, allocate the output, and run func(handle, in, out, n) over
    the first WARMUP samples in calls of `block` (uncounted), so the state is not zero.
    Returns the input and output addresses; the measured call starts at sample WARMUP."""
    inp = m.array_i16(x)
    out = m.alloc(2 * len(x))
    for i in range(0, WARMUP, block):
        m.call(func, handle, inp + 2 * i, out + 2 * i, min(block, WARMUP - i), count=False)
    return inp, out


class OurFilter:
    """A manifest kernel with state_type + init/step/process (every filter we generate)."""
    library = "libcompass"

    def __init__(self, name: str, entry: dict, reference=None):
        self.name = name
        self.reference = reference
        self.entry = entry
        c = entry["c"]
        self.init, self.step, self.process = (_fn_name(c[k]) for k in ("init", "step", "process"))
        self.label = self.process.rsplit("_process", 1)[0]
        self.functions = [self.init, self.step, self.process]

    @classmethod
    def for_kernel(cls, name: str, entry: dict, manifest: dict, reference) -> OurFilter:
        return cls(name, entry, reference)

    def state_bytes(self, m) -> int:
        sym = f"lcb_sizeof_{self.name}"
        return m.read_u32(m.address(sym)) if m.has(sym) else int(self.entry.get("state_bytes", 0))

    def ram_bytes(self, m, block: int) -> int:
        return self.state_bytes(m)

    def run(self, m, block: int, step: bool = False) -> Run:
        m.reset_heap()
        x = test_signal(WARMUP + block)
        state = m.alloc(max(self.state_bytes(m), 4))
        m.call(self.init, state, count=False)
        inp, out = _warm_up(m, self.process, state, x, block)
        if step:
            r = m.call(self.step, state, int(x[WARMUP]))   # int16 argument: sign-extended (AAPCS)
            m.write_i16(out + 2 * WARMUP, [np.int16(np.uint16(r.ret & 0xFFFF))])
        else:
            r = m.call(self.process, state, inp + 2 * WARMUP, out + 2 * WARMUP, block)
        ins, lo, hi, rules = _cost(r)
        y = m.read_i16(out, len(x))
        expected = None if self.reference is None else self.reference(self.name, x)
        ok = None if expected is None else bool(np.array_equal(y, expected))
        return Run(ins, lo, hi, block, rules, ok)


class CmsisFir:
    library = "CMSIS-DSP"

    def __init__(self, func: str, taps):
        self.func = func
        self.label = func
        h = [int(v) for v in taps]
        n = max(4, len(h) + (len(h) & 1))            # CMSIS wants an even count >= 4
        self.taps = h + [0] * (n - len(h))
        self.pcoeffs = self.taps[::-1]               # CMSIS holds the taps time-reversed
        self.functions = ["arm_fir_init_q15", func]

    @classmethod
    def beside(cls, func: str, entry: dict | None) -> CmsisFir | None:
        """func with our FIR's taps (None without our FIR)."""
        return None if entry is None else cls(func, entry["fixed_point"]["coefficients_int"])

    def ram_bytes(self, m, block: int) -> int:
        inst = m.read_u32(m.address("lcb_sizeof_arm_fir_instance_q15"))
        dsp = m.core == "cortex-m4"                  # ARM_MATH_DSP: numTaps + blockSize
        return inst + 2 * (len(self.taps) + block - (0 if dsp else 1))

    def const_bytes(self) -> int:
        return 2 * len(self.taps)

    def run(self, m, block: int) -> Run:
        m.reset_heap()
        x = test_signal(WARMUP + block)
        inst = m.alloc(m.read_u32(m.address("lcb_sizeof_arm_fir_instance_q15")))
        coeffs = m.array_i16(self.pcoeffs)
        state = m.alloc(2 * (len(self.taps) + block))
        m.call("arm_fir_init_q15", inst, len(self.taps), coeffs, state, block, count=False)
        inp, out = _warm_up(m, self.func, inst, x, block)
        r = m.call(self.func, inst, inp + 2 * WARMUP, out + 2 * WARMUP, block)
        ins, lo, hi, rules = _cost(r)
        ok = bool(np.array_equal(m.read_i16(out, len(x)), ref_cmsis_fir(self.taps, x)))
        return Run(ins, lo, hi, block, rules, ok)


class CmsisBiquad:
    library = "CMSIS-DSP"

    def __init__(self, func: str, sos, post_shift: int = CMSIS_BIQUAD_POST_SHIFT):
        self.func = func
        self.label = func
        self.fast = "fast" in func
        self.post_shift = post_shift
        self.coeffs = cmsis_biquad_coeffs(sos, post_shift)
        self.stages = len(self.coeffs) // 6
        self.functions = ["arm_biquad_cascade_df1_init_q15", func]

    @classmethod
    def beside(cls, func: str, entry: dict | None) -> CmsisBiquad | CmsisBiquadQ31 | None:
        """func with our IIR's float sections (None without our IIR); the q31 functions
        through their own adapter."""
        if entry is None:
            return None
        kind = CmsisBiquadQ31 if func.endswith("_q31") else cls
        return kind(func, entry["design"]["sos_float"])

    def ram_bytes(self, m, block: int) -> int:
        return m.read_u32(m.address("lcb_sizeof_arm_biquad_casd_df1_inst_q15")) + 2 * 4 * self.stages

    def const_bytes(self) -> int:
        return 2 * len(self.coeffs)

    def run(self, m, block: int) -> Run:
        m.reset_heap()
        x = test_signal(WARMUP + block)
        inst = m.alloc(m.read_u32(m.address("lcb_sizeof_arm_biquad_casd_df1_inst_q15")))
        coeffs = m.array_i16(self.coeffs)
        state = m.alloc(2 * 4 * self.stages)
        m.call("arm_biquad_cascade_df1_init_q15", inst, self.stages, coeffs, state, self.post_shift,
               count=False)
        inp, out = _warm_up(m, self.func, inst, x, block)
        r = m.call(self.func, inst, inp + 2 * WARMUP, out + 2 * WARMUP, block)
        ins, lo, hi, rules = _cost(r)
        ref = ref_cmsis_biquad(self.coeffs, self.post_shift, x, self.fast)
        ok = bool(np.array_equal(m.read_i16(out, len(x)), ref))
        return Run(ins, lo, hi, block, rules, ok)


class CmsisBiquadQ31:
    """arm_biquad_cascade_df1_q31 (int32 states) and arm_biquad_cas_df1_32x64_q31 (q63 output
    states): q31 in, q31 out. They are fed our int16 test signal << 16; their outputs are
    checked bit for bit against the host model of CMSIS (ref_cmsis_biquad_q31), not against
    ours (other arithmetic: no output saturation, truncation instead of rounding, their own
    Q30 coefficients rounded from the same float sections)."""
    library = "CMSIS-DSP"
    INIT = {"arm_biquad_cascade_df1_q31": ("arm_biquad_cascade_df1_init_q31", "arm_biquad_casd_df1_inst_q31", 4),
            "arm_biquad_cas_df1_32x64_q31": ("arm_biquad_cas_df1_32x64_init_q31",
                                             "arm_biquad_cas_df1_32x64_ins_q31", 8)}

    def __init__(self, func: str, sos, post_shift: int = CMSIS_Q31_POST_SHIFT, reference=None):
        self.func = func
        self.label = func
        self.init, self.instance, self.state_word = self.INIT[func]
        self.wide = self.state_word == 8
        self.post_shift = post_shift
        self.coeffs = cmsis_biquad_coeffs_q31(sos, post_shift)
        self.stages = len(self.coeffs) // 5
        self.functions = [self.init, func]

    def ram_bytes(self, m, block: int) -> int:
        return m.read_u32(m.address(f"lcb_sizeof_{self.instance}")) + 4 * self.state_word * self.stages

    def const_bytes(self) -> int:
        return 4 * len(self.coeffs)

    def run(self, m, block: int) -> Run:
        m.reset_heap()
        x16 = test_signal(WARMUP + block)
        x = x16.astype(np.int64) << Q31_INPUT_SHIFT
        inst = m.alloc(m.read_u32(m.address(f"lcb_sizeof_{self.instance}")))
        coeffs = m.array_i32(self.coeffs)
        state = m.alloc(4 * self.state_word * self.stages)
        m.call(self.init, inst, self.stages, coeffs, state, self.post_shift, count=False)
        inp = m.array_i32(x)
        out = m.alloc(4 * len(x))
        for i in range(0, WARMUP, block):
            m.call(self.func, inst, inp + 4 * i, out + 4 * i, min(block, WARMUP - i), count=False)
        r = m.call(self.func, inst, inp + 4 * WARMUP, out + 4 * WARMUP, block)
        ins, lo, hi, rules = _cost(r)
        y = m.read_i32(out, len(x))
        ok = bool(np.array_equal(y, ref_cmsis_biquad_q31(self.coeffs, self.post_shift, x, self.wide)))
        return Run(ins, lo, hi, block, rules, ok, note=f"q31 in/out: input int16 << {Q31_INPUT_SHIFT}")


class CmsisAtan2:
    library = "CMSIS-DSP"

    def __init__(self, func: str = "arm_atan2_q15"):
        self.func = func
        self.label = func
        self.functions = [func]

    @classmethod
    def beside(cls, func: str, entry: dict | None) -> CmsisAtan2:
        """Needs nothing of our design: measured with or without our atan2."""
        return cls(func)

    def ram_bytes(self, m, block: int) -> int:
        return 0

    def const_bytes(self) -> int:
        return 0

    def run(self, m, block: int) -> Run:
        """`block` calls over the (y, x) points; per-call mean.  Error in degrees vs atan2."""
        m.reset_heap()
        res = m.alloc(4)
        pts = atan2_points(max(block, 64))[:block] if block > 1 else [atan2_points()[5]]
        tot = [0, 0, 0]
        rules: dict = {}
        worst = 0.0
        for y, x in pts:
            r = m.call(self.func, y, x, res)      # q15_t arguments: sign-extended (AAPCS)
            ins, lo, hi, rr = _cost(r)
            tot = [tot[0] + ins, tot[1] + lo, tot[2] + hi]
            for k, (a, b) in rr.items():
                c0, c1 = rules.get(k, (0, 0))
                rules[k] = (c0 + a, c1 + b)
            got = int(m.read_i16(res, 1)[0]) / 8192.0            # Q2.13 radians
            err = math.degrees(math.remainder(got - math.atan2(y, x), 2 * math.pi))
            worst = max(worst, abs(err))
        run = Run(tot[0], tot[1], tot[2], len(pts), rules, True)
        run.note = f"max |error| {worst:.4f} deg over {len(pts)} points"
        run.error_deg = worst
        return run


def parse_q_format(fmt: str):
    mt = re.fullmatch(r"[QqUu](\d+)(?:\.(\d+))?", str(fmt).strip())
    if not mt:
        return None
    return int(mt.group(2)) if mt.group(2) is not None else int(mt.group(1))


class OurAtan2:
    """A manifest kernel of kind "atan2": `<ret> name(int16_t y, int16_t x)`.  Its output
    scale comes from the manifest entry: output.lsb (+ output.unit "rad"/"deg"/"turn"), or
    output.q_format (Qm.n) with output.unit, else it is reported as unknown."""
    library = "libcompass"

    def __init__(self, name: str, entry: dict):
        self.name = name
        self.entry = entry
        c = entry["c"]
        # the function named like the kernel (atan2: c["atan2"]), else the first one listed
        sig = c.get(name) or next(v for v in c.values() if isinstance(v, str) and "(" in v)
        self.signature = sig
        self.func = _fn_name(sig)
        self.label = self.func
        self.functions = [self.func]
        out = entry.get("output", {})
        if "lsb_deg" in out:                       # our binary angle: lsb in degrees
            out = {"lsb": out["lsb_deg"], "unit": "deg"}
        unit = str(out.get("unit", "rad")).lower()
        per = {"rad": 1.0, "radian": 1.0, "radians": 1.0, "deg": math.pi / 180, "degree": math.pi / 180,
               "degrees": math.pi / 180, "turn": 2 * math.pi}.get(unit, 1.0)
        if "lsb" in out:
            self.lsb_rad = float(out["lsb"]) * per
        elif parse_q_format(out.get("q_format", "")) is not None and "unit" in out:
            self.lsb_rad = per / 2 ** parse_q_format(out["q_format"])
        else:
            self.lsb_rad = None

    @classmethod
    def for_kernel(cls, name: str, entry: dict, manifest: dict, reference) -> OurAtan2:
        return cls(name, entry)

    def ram_bytes(self, m, block: int) -> int:
        return 0

    def run(self, m, block: int) -> Run:
        pts = atan2_points(max(block, 64))[:block] if block > 1 else [atan2_points()[5]]
        tot = [0, 0, 0]
        rules: dict = {}
        worst = 0.0
        for y, x in pts:
            r = m.call(self.func, y, x)
            ins, lo, hi, rr = _cost(r)
            tot = [tot[0] + ins, tot[1] + lo, tot[2] + hi]
            for k, (a, b) in rr.items():
                c0, c1 = rules.get(k, (0, 0))
                rules[k] = (c0 + a, c1 + b)
            if self.lsb_rad is not None:
                got = np.int16(np.uint16(r.ret & 0xFFFF)) * self.lsb_rad
                err = math.degrees(math.remainder(got - math.atan2(y, x), 2 * math.pi))
                worst = max(worst, abs(err))
        run = Run(tot[0], tot[1], tot[2], len(pts), rules, None)
        run.error_deg = worst if self.lsb_rad is not None else None
        run.note = (f"max |error| {worst:.4f} deg over {len(pts)} points" if self.lsb_rad is not None
                    else "output scale not in manifest: error not measured")
        return run


class OurCompass:
    """The whole per-sample compass step (kind "compass"): six filtered channels,
    calibration correction, tilt compensation, heading. One call = one sample set.
    Inputs: a level-ish compass with noise (the chain's cost does not depend on the
    values except through the median's insertion search, which noise exercises)."""
    library = "libcompass"

    def __init__(self, name: str, entry: dict, prefix: str):
        self.name = name
        self.entry = entry
        c = entry["c"]
        self.init, self.step = _fn_name(c["init"]), _fn_name(c["step"])
        self.identity = f"{prefix}_cal_params_identity"
        self.label = self.step
        self.functions = [self.init, self.step]

    @classmethod
    def for_kernel(cls, name: str, entry: dict, manifest: dict, reference) -> OurCompass:
        return cls(name, entry, manifest["prefix"])

    def ram_bytes(self, m, block: int) -> int:
        sym = f"lcb_sizeof_{self.name}"
        return m.read_u32(m.address(sym)) if m.has(sym) else 0

    def prepare(self, m) -> tuple:
        """The pointers passed before each sample's vectors: the step's state and calibration."""
        state, cal = m.alloc(8192), m.alloc(256)
        m.call(self.init, state, count=False)
        m.call(self.identity, cal, count=False)
        return state, cal

    def run(self, m, block: int) -> Run:
        m.reset_heap()
        rng = np.random.default_rng(SEED)
        before = self.prepare(m)
        out = m.alloc(256)
        total = [0, 0, 0]
        rules: dict = {}
        # a step that evaluates once every `period` steps: measure whole periods
        period = int(self.entry.get("period", 1))
        steps = -(-block // period) * period
        longest = 0
        for i in range(WARMUP + steps):
            mag, acc = compass_inputs(rng)
            r = m.call(self.step, *before, m.array_i16(mag), m.array_i16(acc), out, count=i >= WARMUP)
            if i >= WARMUP:
                _accumulate(total, rules, r)
                longest = max(longest, r.cost.hi)
        note = "status " + str(r.ret & 0xFF)
        if period > 1:
            note += f"; evaluates every {period} steps, the longest step {longest} est. cycles"
        return Run(total[0], total[1], total[2], steps, rules, None, note=note)


class OurHeading(OurCompass):
    """One heading call (kind "heading"): tilt compensation, the two atan2 and the square
    root of one sample set, on the compass step's inputs unfiltered."""

    def __init__(self, name: str, entry: dict, prefix: str):
        self.name = name
        self.entry = entry
        self.step = _fn_name(entry["c"]["heading"])
        self.label = self.step
        self.functions = [self.step]

    def prepare(self, m) -> tuple:
        return ()


# --- per-call kernels of the budget table (issue 18) ------------------------------------

def compass_inputs(rng) -> tuple[np.ndarray, np.ndarray]:
    """One sample set of the compass step's inputs: a level-ish compass with noise."""
    mag = np.round([4000, -1500, 6000] + rng.normal(0, 40, 3)).astype(np.int16)
    acc = np.round([300, -200, 8192] + rng.normal(0, 30, 3)).astype(np.int16)
    return mag, acc


@dataclass(frozen=True)
class Call:
    """One function of a kernel measured per call for the cycle budget: its name (without
    the prefix), its arguments after the state (OurCall._args: what each name passes), the
    initialisers called on the state first ((function, extra int arguments...)), and
    whether it takes a state at all."""
    function: str
    arguments: tuple[str, ...]
    init: tuple[tuple, ...] = ()
    state: bool = True


# The arguments: the compass inputs (mag, accel), a set/reset pair around them, identity
# calibration parameters, LC_FRAME_MAG (sensor 0), a position in 1e-7 deg (within the
# thesis table's latitudes), an output buffer.

# kind -> the calls of its per-sample (or per-use) work
PER_CALL = {
    "disturbance": (Call("disturbance_update", ("mag", "accel", "out"),
                         (("disturbance_init",), ("disturbance_set_reference", 8192, 8192, 0))),),
    "calibration": (Call("cal_correct", ("params", "mag", "out"), state=False),
                    Call("cal_minmax_add", ("mag",), (("cal_minmax_init",),)),
                    Call("cal_ellipse_add", ("mag",), (("cal_ellipse_init",),))),
    "calibration3d": (Call("cal3d_add", ("mag",), (("cal3d_init",),)),),
    "setreset": (Call("setreset_update", ("set", "reset", "out"), (("setreset_init",),)),),
    "frame": (Call("frame_check", ("params", "sensor"), state=False),),
    "wmm_table": (Call("wmm_table_lookup", ("latitude", "longitude", "out"), state=False),),
}
STATE_BYTES = 4096      # every state struct of the library fits


class OurCall:
    """A kernel function measured per call (the cycle budget's kernels without a filter
    API): `block` calls on inputs that vary per call, their mean per call. Outputs are
    not compared with the host (as for the heading and the compass step)."""
    library = "libcompass"

    def __init__(self, prefix: str, call: Call):
        self.prefix = prefix
        self.call = call
        self.func = f"{prefix}_{call.function}"
        self.label = self.func
        self.functions = [self.func]

    @classmethod
    def for_kernel(cls, name: str, entry: dict, manifest: dict, reference) -> list:
        return [cls(manifest["prefix"], c) for c in PER_CALL[entry.get("kind", name)]]

    def ram_bytes(self, m, block: int) -> int:
        return 0

    def _args(self, m, rng, params: int) -> list[int]:
        mag, acc = compass_inputs(rng)
        values = {"mag": lambda: m.array_i16(mag), "accel": lambda: m.array_i16(acc),
                  "set": lambda: m.array_i16(mag + 200), "reset": lambda: m.array_i16(-mag + 200),
                  "params": lambda: params, "sensor": lambda: 0,
                  "latitude": lambda: int(rng.uniform(-55.0, 70.0) * 1e7),
                  "longitude": lambda: int(rng.uniform(-180.0, 180.0) * 1e7), "out": lambda: m.alloc(128)}
        return [values[a]() for a in self.call.arguments]

    def run(self, m, block: int) -> Run:
        m.reset_heap()
        rng = np.random.default_rng(SEED)
        state = m.alloc(STATE_BYTES) if self.call.state else None
        params = m.alloc(256)
        m.call(f"{self.prefix}_cal_params_identity", params, count=False)
        for fn, *extra in self.call.init:
            m.call(f"{self.prefix}_{fn}", state, *extra, count=False)
        head = [state] if state is not None else []
        for _ in range(WARMUP):
            m.call(self.func, *head, *self._args(m, rng, params), count=False)
        total = [0, 0, 0]
        rules: dict = {}
        for _ in range(block):
            _accumulate(total, rules, m.call(self.func, *head, *self._args(m, rng, params)))
        return Run(total[0], total[1], total[2], block, rules, None,
                   note=f"per call, after {WARMUP} warm-up calls; arguments: {', '.join(self.call.arguments)}")
