"""Equivalent mutants whose object code differs, each with the reason it cannot change an
output and the check that shows it. `compassgen mutants` runs the check on a survivor
(original and mutant library both loaded, in a forked child) and calls the mutant
equivalent only when the check passes; object-code-identical mutants need no listing
(verify/object_code.py).

A listing names its site prefix-free: the file stem ("atan2" is <prefix>_atan2.c), the
function and the changed line as Mutant.describe() writes it, `{p}` / `{P}` standing for
the prefix. Its check compares the two libraries on every input where the mutated
expression can decide differently (the "differing set"), which for a comparison with a
constant is where its two sides are equal: an exhaustive check of the only inputs that
matter, stated in `method`."""
from __future__ import annotations

import itertools
import math
import os
import re
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Callable

import numpy as np

from ..bindings.api import Heading, Library, c_function_name
from .mutate import Mutant


@dataclass(frozen=True)
class Equivalent:
    stem: str
    function: str
    changes: tuple[str, ...]        # the listed sites (several mutants may share a reason)
    reason: str
    method: str
    check: Callable[[Library, Library], bool]

    def holds(self, original: Path, mutant: Path) -> bool:
        """Load both libraries (each built in its own folder beside it) and run the check."""
        from ..pipeline import load_library

        libraries = [load_library(d, build_dir=Path(d).parent / "equivalence-cffi") for d in (original, mutant)]
        return bool(self.check(*libraries))


def _source(library: Library, stem: str) -> str:
    return (library.directory / "src" / f"{library.manifest['prefix']}_{stem}.c").read_text()


def shift_by_zero(stem: str, variable: str):
    """A check for `if (bits > 16u)` mutated to decide differently at bits = 16 only: the
    guarded block (in the mutant's own text) shifts `variable`s by bits - 16u and does
    nothing else, so on the differing set it shifts by 0, the identity (symbolic)."""
    block = (f"        const uint32_t shift = bits - 16u;\n        {variable[0]} = {variable[0]} >> shift;\n"
             f"        {variable[1]} = {variable[1]} >> shift;\n    }}\n")

    def check(original: Library, mutant: Library) -> bool:
        text = _source(mutant, stem)
        return any(text.count(f"if (bits {cond}) {{\n" + block) == 1 for cond in (">= 16u", "> 15u"))

    return check


INT16 = np.arange(-32768, 32768, dtype=np.int64)


def _atan2_on_the_x_axis(original: Library, mutant: Library) -> bool:
    """lc_atan2(0, x) (the scalar and the process form) and lc_atan2_32(0, x) for every
    int16 x and the int32 edges."""
    zeros = np.zeros_like(INT16)
    if not np.array_equal(original.atan2.process(zeros, INT16), mutant.atan2.process(zeros, INT16)):
        return False
    if any(original.atan2(0, x) != mutant.atan2(0, x) for x in INT16.tolist()):
        return False
    xs = [-(2**31), -(2**31) + 1, -65537, -65536, -65535, 65535, 65536, 65537, 2**31 - 1, *range(-300, 301)]
    return all(original.atan2.atan2_32(0, x) == mutant.atan2.atan2_32(0, x) for x in xs)


def init_memory_effect(stem: str, original: Library, mutant: Library) -> bool:
    """The filter `stem`'s init (manifest "init", "state_type") leaves the same bytes in its
    state struct and in 64 bytes after it, whatever the memory held before (filled 0x00,
    0xA5, 0xFF), in both libraries."""
    def effect(library: Library, fill: int) -> bytes:
        c = library.manifest["kernels"][stem]["c"]
        function, state_type = c["init"].split("(")[0].split()[-1], c["state_type"]
        ffi = library.ffi
        size = ffi.sizeof(state_type) + 64
        memory = ffi.new("uint8_t[]", size)
        ffi.memmove(memory, bytes([fill]) * size, size)
        getattr(library.lib, function)(ffi.cast(f"{state_type} *", memory))
        return bytes(ffi.buffer(memory))

    return all(effect(original, fill) == effect(mutant, fill) for fill in (0x00, 0xA5, 0xFF))


def flag_only(stem: str, field: str):
    """A check for a non-zero constant replaced by another one in `field = c;`: every use
    of the field in the kernel's C is an assignment or a comparison with 0 (symbolic, on
    the mutant's own text), so 1 and 2 are the same flag."""
    def check(original: Library, mutant: Library) -> bool:
        from .mutate import tokenize

        # the kernel's own file: the field is a member of its state struct (no other source
        # of the library names that struct's members)
        for text in (_source(mutant, stem),):
            tokens = [t.text for t in tokenize(text)]
            for i in range(len(tokens) - 2):
                if "".join(tokens[i:i + 3]) != field:
                    continue
                after = tokens[i + 3:i + 5]
                if after[:1] == ["="]:
                    value = tokens[i + 4].rstrip("uU")
                    if not value.isdigit():
                        return False
                elif after not in (["==", "0u"], ["!=", "0u"]):
                    return False
        return True

    return check


def local_flag_only(stem: str, function: str, name: str):
    """A check for a non-zero constant replaced by another one where a local variable gets
    it: every use of `name` in the mutant's function is its declaration, an assignment or a
    comparison with 0u, so 1 and 2 are the same flag (symbolic)."""
    def check(original: Library, mutant: Library) -> bool:
        from .mutate import tokenize

        tokens = [t.text for t in tokenize(_function_text(mutant, stem, function))]
        compared = 0
        for i, token in enumerate(tokens):
            if token != name:
                continue
            declared = tokens[i - 1] == "uint8_t" and tokens[i + 1] in ("=", ";")
            assigned = tokens[i + 1] == "=" and tokens[i - 1] in (";", "{", "}")
            if tokens[i + 1:i + 3] in (["==", "0u"], ["!=", "0u"]):
                compared += 1
            elif not (declared or assigned):
                return False
        return compared > 0

    return check


def local_flag_equivalent(stem: str, function: str, name: str, change: str) -> Equivalent:
    return Equivalent(stem, function, (change,), f"{name} is a local flag: every use of it compares it with 0u",
                      f"symbolic: every use of {name} in the mutant's function is its declaration, an assignment "
                      "or a comparison with 0u", local_flag_only(stem, function, name))


def _text_holds(library: Library, stem: str, text: str) -> bool:
    """Whether the library's <prefix>_<stem>.c holds text ({P} standing for the prefix) once."""
    return _source(library, stem).count(text.replace("{P}", library.manifest["prefix"].upper())) == 1


def init_loop_equivalent(stem: str, macro: str) -> Equivalent:
    """The ring-clearing loop of a window filter's init run once more (`<` -> `<=`)."""
    return Equivalent(
        stem, f"{{p}}_{stem}_init", (f"for (i = 0u; i [< -> <=] {{P}}_{macro}_N; i++) {{",),
        "the extra iteration writes one element past the ring, into the struct's next member, which the same init "
        "zeroes (again) before it returns: undefined behaviour (an index one past an array) that UBSan reports, "
        "but the same bytes",
        "init's memory effect: the state struct and 64 bytes after it, from three fill patterns (init reads no "
        "state, so no prior content can matter)", partial(init_memory_effect, stem))


def tie_equivalent(stem: str, function: str, changes: tuple[str, ...]) -> Equivalent:
    """A comparison of the new sample with a kept one made non-strict (`<` -> `<=`, `>` ->
    `>=`): it decides differently only when the two are equal, where moving the new sample
    past the kept one (a sorted window) or storing it in its place (an extreme) leaves the
    same int16 values, the same bytes."""
    return Equivalent(
        stem, function, changes,
        "decides differently only for a sample equal to the one it is compared with; there both branches leave "
        "the same values (an equal sample moved past, or stored over its equal)",
        "bounded exhaustive: every sequence over {-1, 0, 1} of N + 3 samples (over {0, 1} of N + 4 for a window "
        "too long for that), each from init, outputs compared", partial(_ties_exhaustive, stem))


TIE_SEQUENCES = 200_000


def tie_sequences(window: int) -> np.ndarray:
    """Every sequence over {-1, 0, 1} of window + 3 samples (the window full, then three
    replacements), or over {0, 1} of window + 4 where that would be more than TIE_SEQUENCES."""
    alphabet, length = ((-1, 0, 1), window + 3) if 3 ** (window + 3) <= TIE_SEQUENCES else ((0, 1), window + 4)
    return np.array(list(itertools.product(alphabet, repeat=length)), dtype=np.int16)


def _ties_exhaustive(stem: str, original: Library, mutant: Library) -> bool:
    """The filter on every tie_sequences() sequence, each from init: the same outputs."""
    for row in tie_sequences(original.manifest["kernels"][stem]["design"]["window"]):
        outputs = []
        for library in (original, mutant):
            library[stem].reset()
            outputs.append(library[stem].process(row))
        if not np.array_equal(outputs[0], outputs[1]):
            return False
    return True


def _random_runs(stem: str, original: Library, mutant: Library) -> bool:
    """The filter on 20 000 full-scale random samples and 20 000 of five levels: the same outputs."""
    rng = np.random.default_rng(19)
    x = np.r_[rng.integers(-32768, 32768, 20000), rng.choice([-32768, -1, 0, 1, 32767], 20000)].astype(np.int16)
    outputs = []
    for library in (original, mutant):
        library[stem].reset()
        outputs.append(library[stem].process(x))
    return np.array_equal(outputs[0], outputs[1])


def flag_equivalent(stem: str, function: str, field: str) -> Equivalent:
    """`field = 1u` -> `2u` where the field is a flag (its uses: assignments of constants and
    comparisons with 0u)."""
    return Equivalent(stem, function, (f"{field} = [1u -> 2u];",),
                      f"{field.split('->')[-1]} is a flag: every use of it compares it with 0",
                      f"symbolic: every use of {field} in the kernel's C is an assignment of a constant or a "
                      "comparison with 0u", flag_only(stem, field))


def _fir_pairs_only_from_odd_starts(original: Library, mutant: Library) -> bool:
    """The mutant's fir_block (its own text) reaches by_wrap only on the else branch of
    `(s & 1u) == 0u`, so with s odd there: (s + 2) / 2 = (s + 1) / 2 (symbolic)."""
    return _text_holds(mutant, "fir", (
        "        if (((s & 1u) == 0u) || ((i + 1u) == count)) {\n"
        "            out[i] = fir_sample(state, in[i]);\n            i += 1u;\n        } else {\n"
        "            const uint32_t by_count = (count - i) / 2u;\n"
        "            const uint32_t by_wrap = (s + 2u) / 2u;\n")) and _source(mutant, "fir").count("by_wrap") == 3


def _atan2_32_at_the_largest_unreduced(original: Library, mutant: Library) -> bool:
    """lc_atan2_32 where the larger magnitude is exactly 0xFFFF (the only pairs where `big >
    0xFFFFu` and its mutants `>=`, `> 0xFFFEu` decide differently): the other magnitude
    every value 0..0xFFFF, in either component, all four signs."""
    for other in range(0x10000):
        for y, x in ((0xFFFF, other), (other, 0xFFFF)):
            for sy, sx in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
                if original.atan2.atan2_32(sy * y, sx * x) != mutant.atan2.atan2_32(sy * y, sx * x):
                    return False
    return True


def _atan2_32_block_shifts_by_bit_length(original: Library, mutant: Library) -> bool:
    """The mutant's reduction block (its own text) shifts ay and ax by bit_length(big) - 16
    and does nothing else: at big = 0xFFFF that is a shift by 16 - 16 = 0 (symbolic)."""
    block = ("        const uint32_t shift = {p}_bit_length32(big) - 16u;\n        ay = ay >> shift;\n"
             "        ax = ax >> shift;\n    }\n").replace("{p}", mutant.manifest["prefix"])
    return any(_text_holds(mutant, "atan2", f"    if (big {cond}) {{\n" + block) for cond in (">= 0xFFFFu", "> 0xFFFEu"))


def _correct_at_the_int16_edges(original: Library, mutant: Library) -> bool:
    """<prefix>_cal_correct where the unsaturated result is exactly 32767 or -32768 (the
    identity maps raw to itself) and one beyond (a gain of 2 on +-16384)."""
    prefix = original.manifest["prefix"]
    outputs = []
    for library in (original, mutant):
        ffi, lib = library.ffi, library.lib
        params = ffi.new(f"{prefix}_cal_params_t *")
        getattr(lib, f"{prefix}_cal_params_identity")(params)
        out = ffi.new("int16_t[3]")
        rows = []
        for raw in ((32767, -32768, 0), (-32768, 32767, 1), (16384, -16384, 32767)):
            getattr(lib, f"{prefix}_cal_correct")(params, ffi.new("int16_t[3]", raw), out)
            rows.append(tuple(out))
        params.shift = 0                                         # gain 2: 16384 -> 32768, saturated
        getattr(lib, f"{prefix}_cal_params_seal")(params)
        getattr(lib, f"{prefix}_cal_correct")(params, ffi.new("int16_t[3]", (16384, -16384, -16385)), out)
        rows.append(tuple(out))
        outputs.append(rows)
    return outputs[0] == outputs[1] and (32767, -32768, 0) in outputs[0]


def _limit_at_zero_jump(original: Library, mutant: Library) -> bool:
    """The limit filter where the jump is 0 (x equal to the last output), for every int16
    level: each level twice in a row, from init (each first one is a jump of 1, accepted)."""
    x = np.repeat(np.arange(-32768, 32768), 2).astype(np.int16)
    outputs = []
    for library in (original, mutant):
        library["limit"].reset()
        outputs.append(library["limit"].process(x))
    return np.array_equal(outputs[0], outputs[1])


SETRESET_BOUND = 1 << 29          # the estimate's clamp (design/setreset.py ESTIMATE_LIMIT)


def _setreset_beyond_the_bound(original: Library, mutant: Library) -> bool:
    """<prefix>_setreset_offset and _correct (every int16 sample, both polarities) of states
    whose estimates are at the bound and beyond it (+-(2^29 + 1) and farther, to the int32
    edges): the clamp's only inputs that a changed bound or clamped value treats otherwise."""
    beyond = [SETRESET_BOUND + d for d in (0, 1, 2, 3, 1 << 20)] + [2**30, 2**31 - 1]
    estimates = beyond + [-e for e in beyond] + [-(2**31)]
    samples = np.repeat(INT16[:, None], 3, axis=1)
    for group in range(0, len(estimates), 3):
        offsets = (estimates[group:group + 3] * 3)[:3]
        outputs = []
        for library in (original, mutant):
            sr = library["setreset"]
            sr.reset()
            for i, v in enumerate(offsets):
                sr.state.offset[i] = v
            sr.state.pairs = 1
            outputs.append([sr.offset()] + [sr.correct(samples, polarity) for polarity in (0, 1)])
        if not all(np.array_equal(a, b) for a, b in zip(*outputs)):
            return False
    return True


def _iir_output_accumulator_even(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's text: every product summed into the accumulator that
    iir_output rounds (from its `acc = ` to `y = iir_output(acc, ...)`) has an even
    coefficient, so the accumulator is even; and 40 000 random samples give the same outputs."""
    import re

    text = _source(mutant, "iir")
    block = re.search(r"\n    acc = ((?:(?!\n    acc = ).)*?)\n    y = iir_output\(acc, \d+u\);", text, re.S)
    if block is None:
        return False
    products = re.findall(r"\(\(int64_t\)\(?(-?\d+)\)? \* \(int64_t\)\w+(?:\[\d+\])?\)", block.group(1))
    terms = block.group(1).count(" * ")
    return bool(products) and len(products) == terms and all(int(c) % 2 == 0 for c in products) \
        and _random_runs("iir", original, mutant)


def _correct_paths_at_the_offset_limit(original: Library, mutant: Library) -> bool:
    """<prefix>_cal_correct with offsets at the path limit 2^23 and one either side (the
    only offsets a changed limit or comparison sends down the other path), on each axis and
    on all, with full-scale and random matrices, every shift, edge and random samples."""
    prefix = original.manifest["prefix"]
    rng = np.random.default_rng(23)
    edges = [2**23 - 1, 2**23, 2**23 + 1]
    edges += [-e for e in edges]
    offsets = [tuple(e if k == axis else int(rng.integers(-2**23, 2**23 + 1)) for k in range(3))
               for e in edges for axis in range(3)] + [(e, -e, e) for e in edges]
    matrices = [tuple([32767] * 9), tuple([-32768] * 9)] + [tuple(int(v) for v in rng.integers(-32768, 32768, 9))
                                                            for _ in range(4)]
    raws = [(-32768, -32768, -32768), (32767, 32767, 32767), (-32768, 32767, 0), (1, -1, 0)]
    raws += [tuple(int(v) for v in rng.integers(-32768, 32768, 3)) for _ in range(8)]
    outputs = []
    for library in (original, mutant):
        ffi, lib = library.ffi, library.lib
        params = ffi.new(f"{prefix}_cal_params_t *")
        out = ffi.new("int16_t[3]")
        rows = []
        for offset, matrix, shift in itertools.product(offsets, matrices, range(16)):
            params.shift = shift
            params.offset = list(offset)
            params.matrix = list(matrix)
            for raw in raws:
                getattr(lib, f"{prefix}_cal_correct")(params, ffi.new("int16_t[3]", raw), out)
                rows.append(tuple(out))
        outputs.append(rows)
    return outputs[0] == outputs[1]


def _compass_run_from_any_memory(original: Library, mutant: Library) -> bool:
    """The compass step from init on memory filled with 0x00, 0xA5, 0xFF and random bytes:
    a level device at rest through settling, a trusted stretch, a field 25 % too strong for
    2200 samples (disturbed, held, the hold running out) and back, another heading, a tilt,
    a calibration refused for its checksum meanwhile: every output field equal."""
    from ..design.calibration.kernel import identity_params

    rng = np.random.default_rng(31)
    n = 3600
    mag = np.tile([3547.0, -2048.0, 7094.0], (n, 1))          # heading 30 deg, inclination 60 deg
    mag[600:2800] *= 1.25                                     # longer than the hold (2000 samples here)
    mag[3000:] = [-2048.0, -3547.0, 7094.0]                   # another heading, trusted again
    acc = np.tile([0.0, 0.0, -8192.0], (n, 1))
    acc[3300:3400] = [0.0, 5000.0, -6000.0]                   # tilted
    mag, acc = np.round(mag).astype(np.int16), np.round(acc).astype(np.int16)
    fills = [bytes([f]) for f in (0x00, 0xA5, 0xFF)] + [None]
    outputs = []
    for library in (original, mutant):
        compass = library["compass"]
        runs = []
        for fill in fills:
            buffer = library.ffi.buffer(compass.state)
            noise = rng.integers(0, 256, len(buffer), np.uint8).tobytes()
            buffer[:] = fill * len(buffer) if fill is not None else noise
            compass.reset()
            first = compass.process(mag[:2900], acc[:2900])
            refused = compass.process(mag[2900:3200], acc[2900:3200], cal=identity_params(), checksum=0x12345678)
            runs.append([first, refused, compass.process(mag[3200:], acc[3200:])])
        rng = np.random.default_rng(31)          # the same random bytes for the mutant
        outputs.append(runs)
    same = all(np.array_equal(a[k], b[k]) for ra, rb in zip(*outputs) for a, b in zip(ra, rb) for k in a)
    return same and _identity_forms_are_the_identity(original)


def _identity_forms_are_the_identity(library: Library) -> bool:
    """<prefix>_cal_correct with every struct <prefix>_frame_is_identity accepts (shift s in
    1..15, diagonal 2^(15 - s), no offset): every int16 value on each axis unchanged."""
    prefix = library.manifest["prefix"]
    ffi, lib = library.ffi, library.lib
    params = ffi.new(f"{prefix}_cal_params_t *")
    out = ffi.new("int16_t[3]")
    correct = getattr(lib, f"{prefix}_cal_correct")
    for shift in range(1, 16):
        getattr(lib, f"{prefix}_cal_params_identity")(params)
        params.shift = shift
        params.matrix = [(1 << (15 - shift)) if i in (0, 4, 8) else 0 for i in range(9)]
        if getattr(lib, f"{prefix}_frame_is_identity")(params) != 1:
            return False
        for v in range(-32768, 32768):
            raw = (v, -1 - v, v // 2)
            correct(params, ffi.new("int16_t[3]", raw), out)
            if tuple(out) != raw:
                return False
    return True


def _compass_identity_installed(original: Library, mutant: Library) -> bool:
    """An identity accelerometer calibration and alignment installed (every identity form
    the checks accept) after non-identity ones and from init, random samples through the
    step after each: every output field equal; and the identity forms are the identity."""
    from ..design.calibration.alignment import alignment_from_angles, quantize_alignment
    from ..design.calibration.kernel import METHOD_CODES, CalParams, identity_params

    gain = original.manifest["kernels"]["frame"]["accelerometer_limits"]["nominal_gain"]
    accel = CalParams(shift=6, method=METHOD_CODES["accel_six_position"], offset=(256, -512, 1024),
                      matrix=tuple(int(round(g * gain * 512)) if i in (0, 4, 8) else 0
                                   for i, g in enumerate([1.02, 0, 0, 0, 0.99, 0, 0, 0, 1.01])))
    rotation = quantize_alignment(alignment_from_angles(0.3, 3.0))
    identities = [identity_params()] + [CalParams(shift=s, method=0, offset=(0, 0, 0),
                                                  matrix=tuple((1 << (15 - s)) if i in (0, 4, 8) else 0
                                                               for i in range(9))) for s in range(2, 16)]
    rng = np.random.default_rng(37)
    mag = rng.integers(-20000, 20000, (60, 3)).astype(np.int16)
    acc = rng.integers(-20000, 20000, (60, 3)).astype(np.int16)
    outputs = []
    for library in (original, mutant):
        compass = library["compass"]
        compass.reset()
        runs, accepted = [compass.process(mag, acc)], 0
        for setter, other in ((compass.set_accel_cal, accel), (compass.set_alignment, rotation)):
            for identity in identities:
                runs.append(setter(other))
                runs.append(compass.process(mag, acc))
                status = setter(identity)
                accepted += status == 0
                runs += [status, compass.process(mag, acc)]
        outputs.append((runs, accepted))
    (runs_a, accepted_a), (runs_b, accepted_b) = outputs
    same = accepted_a == accepted_b >= 2 and all(
        (a == b) if isinstance(a, int) else all(np.array_equal(a[k], b[k]) for k in a) for a, b in zip(runs_a, runs_b))
    return same and _identity_forms_are_the_identity(original)


def _compass_without_vertical_gravity(original: Library, mutant: Library) -> bool:
    """The step on accelerometer readings with no vertical component (d_z = 0, the only
    value where dz < 0 and dz <= 0 differ), edge and random horizontal ones, each held."""
    rng = np.random.default_rng(41)
    horizontal = [(1, 0), (0, 1), (-1, 0), (0, -1), (32767, 0), (-32768, -32768), (5000, -7000)]
    horizontal += [tuple(int(v) for v in rng.integers(-32768, 32768, 2)) for _ in range(8)]
    acc = np.repeat(np.array([(x, y, 0) for x, y in horizontal], np.int16), 30, axis=0)
    mag = np.tile(np.array([3547, -2048, 7094], np.int16), (len(acc), 1))
    outputs = []
    for library in (original, mutant):
        library["compass"].reset()
        outputs.append(library["compass"].process(mag, acc))
    return all(np.array_equal(outputs[0][k], outputs[1][k]) for k in outputs[0])


def _tilt_limit_never_met(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's text: lhs = mz^2 2^16 and rhs = 49152 |d|^2 with mz = |d_z|;
    exhaustive: lhs = rhs means 4 d_z^2 = 3 |d|^2, i.e. d_z^2 = 3 (d_x^2 + d_y^2); for every
    |d_z| <= 32768 no pair |d_x|, |d_y| <= 32768 solves it but (0, 0, 0), which the d2 == 0
    branch takes first."""
    text = _source(mutant, "compass")
    if not all(t in text for t in ("const uint64_t lhs = ((uint64_t)mz * (uint64_t)mz) * 65536u;",
                                   "const uint64_t rhs = (uint64_t)49152u * (uint64_t)d2;",
                                   "tilted = ((dz < 0) || (lhs <= rhs)) ? 1u : 0u;")):
        return False
    ax = np.arange(0, 32769, dtype=np.int64)
    for az in range(3, 32769, 3):                    # 3 | d_z^2 needs 3 | d_z
        rest = az * az // 3 - ax * ax
        rest = rest[rest >= 0]
        roots = np.floor(np.sqrt(rest.astype(np.float64))).astype(np.int64)
        if np.any((roots * roots == rest) & (roots <= 32768)):
            return False
    return True


def _cal_identity_memory_effect(original: Library, mutant: Library) -> bool:
    """<prefix>_cal_params_identity on a struct and 64 bytes after it filled with 0x00, 0xA5
    or 0xFF: the same bytes in both libraries (it reads nothing of the struct but what it
    has written)."""
    def effect(library: Library, fill: int) -> bytes:
        prefix, ffi = library.manifest["prefix"], library.ffi
        size = ffi.sizeof(f"{prefix}_cal_params_t") + 64
        memory = ffi.new("uint8_t[]", size)
        ffi.memmove(memory, bytes([fill]) * size, size)
        getattr(library.lib, f"{prefix}_cal_params_identity")(ffi.cast(f"{prefix}_cal_params_t *", memory))
        return bytes(ffi.buffer(memory))

    return all(effect(original, fill) == effect(mutant, fill) for fill in (0x00, 0xA5, 0xFF))


def _vectors_of_15_bits(seed: int, n: int) -> np.ndarray:
    """n int16 vectors whose largest |component| has exactly 15 bits (2^14 .. 2^15 - 1),
    one component there (either sign), the others smaller, and the edges."""
    rng = np.random.default_rng(seed)
    v = rng.integers(-16383, 16384, (n, 3))
    v[np.arange(n), rng.integers(0, 3, n)] = rng.integers(16384, 32768, n) * rng.choice([-1, 1], n)
    edges = [[16384, 0, 0], [-16384, 1, -1], [32767, 32767, 32767], [-32767, 16384, -16384], [0, 0, 32767]]
    return np.concatenate([v, edges])


def _heading_at_15_bits(original: Library, mutant: Library) -> bool:
    """lc_heading where the field's or the down vector's largest |component| has exactly 15
    bits (the only vectors where `bits < 15u` and its mutants decide differently), the other
    vector anywhere and at 15 bits too: every output field compared."""
    n = 20_000
    fifteen = (_vectors_of_15_bits(15, n), _vectors_of_15_bits(16, n))
    anywhere = np.random.default_rng(17).integers(-32768, 32768, fifteen[0].shape)
    for mag, acc in ((fifteen[0], anywhere), (anywhere, fifteen[1]), fifteen):
        a, b = original.heading.process(mag, acc), mutant.heading.process(mag, acc)
        if not all(np.array_equal(a[f], b[f]) for f in Heading.FIELDS):
            return False
    return True


def _atan2_32_right_half(original: Library, mutant: Library) -> bool:
    """atan2_32(y, x) with x >= 0 lies in [-90, 90] deg (outside (16384, 49152)) in both
    libraries, alike: 200 000 pairs (y any int32, x >= 0; the axes, the int32 edges, |y| >> x)."""
    rng = np.random.default_rng(180)
    ys = np.concatenate([rng.integers(-(2**31), 2**31, 100_000), rng.integers(-70000, 70000, 100_000)])
    xs = np.concatenate([rng.integers(0, 2**31, 100_000), rng.integers(0, 4, 100_000)])
    edge = [-(2**31), -(2**31) + 1, -1, 0, 1, 2**31 - 1]
    pairs = list(zip(ys.tolist(), xs.tolist())) + [(y, x) for y in edge for x in (0, 1, 2**31 - 1)]
    for y, x in pairs:
        a = original.atan2.atan2_32(int(y), int(x))
        if 16384 < a < 49152 or a != mutant.atan2.atan2_32(int(y), int(x)):
            return False
    return True


def _right_half_angles_avoid_180(original: Library, mutant: Library) -> bool:
    """lc_heading_signed receives atan2_32(y, x) with x >= 0 (pitch: x = sqrt(d_y^2 + d_z^2),
    roll: x = sqrt(d_x^2 + d_z^2)): an angle in [-90, 90] deg, never 32767 or 32768 (180 deg),
    the only values where the mutants decide differently. Checked on 200 000 pairs and pitch
    and roll compared."""
    if not _atan2_32_right_half(original, mutant):
        return False
    vectors = np.random.default_rng(181).integers(-32768, 32768, (20_000, 3))
    a, b = original.heading.process(vectors, vectors[::-1]), mutant.heading.process(vectors, vectors[::-1])
    return all(np.array_equal(a[f], b[f]) for f in ("pitch", "roll"))


def _same_disturbance_outputs(original: Library, mutant: Library, mag, acc) -> bool:
    """The detector from init over (mag, acc) in both libraries: every output field equal."""
    results = []
    for library in (original, mutant):
        library.disturbance.reset()
        results.append(library.disturbance.process(mag, acc))
    return all(np.array_equal(results[0][f], results[1][f]) for f in results[0])


def _disturbance_vector_pairs(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """n random full-scale pairs, n pairs whose dot product is 0 (m in the plane of two
    axes, a along the third), n whose cross product is 0 (a = -m, -m/2, m and its sign
    flips), n with one or both vectors 0, and the int16 edges."""
    rng = np.random.default_rng(seed)
    full = rng.integers(-32768, 32768, (n, 3))
    plane = full.copy()
    axis = rng.integers(0, 3, n)
    plane[np.arange(n), axis] = 0
    along = np.zeros((n, 3), dtype=np.int64)
    along[np.arange(n), axis] = rng.integers(-32768, 32768, n)
    half = rng.integers(-16384, 16384, (n, 3))
    parallel = half * rng.choice([-2, -1, 1], (n, 1))
    zero = np.where(rng.random((n, 1)) < 0.5, 0, full)
    edges = np.array(list(itertools.product((-32768, -1, 0, 1, 32767), repeat=3)))
    mag = np.concatenate([full, plane, half, zero, np.zeros((n, 3), np.int64), edges, edges])
    acc = np.concatenate([full[::-1], along, parallel, np.zeros((n, 3), np.int64), full, edges, edges[::-1]])
    return mag.astype(np.int16), acc.astype(np.int16)


def _disturbance_state(library: Library):
    """A state buffer of the detector (fields by name, compassgen/verify/c_struct.py) after
    init, and the manifest's C entry."""
    from .c_struct import StateBuffer

    c = library.manifest["kernels"]["disturbance"]["c"]
    header = (library.directory / "include" / c["header"]).read_text()
    buffer = StateBuffer(library.ffi, c["state_type"], header)
    getattr(library.lib, c_function_name(c["init"]))(buffer.pointer)
    return buffer, c


def _disturbance_from_states(library: Library, states: list[dict], mag, acc) -> list[bytes]:
    """For each state (fields set over init's state), the detector through (mag, acc) one
    update at a time: the state's and the result's bytes after every update."""
    ffi = library.ffi
    c = library.manifest["kernels"]["disturbance"]["c"]
    update = getattr(library.lib, c_function_name(c["update"]))
    out = ffi.new(f"{c['result_type']} *")
    seen = []
    for fields in states:
        buffer, _ = _disturbance_state(library)
        record = buffer.fields
        for name, value in fields.items():
            record[name] = value
        for m, a in zip(mag, acc):
            update(buffer.pointer, ffi.new("int16_t[3]", list(m)), ffi.new("int16_t[3]", list(a)), out)
            seen.append(bytes(ffi.buffer(buffer.raw)) + bytes(ffi.buffer(out)))
    return seen


def _disturbance_averages_at_the_clamp(original: Library, mutant: Library) -> bool:
    """Both averages at every value from 2^16 2^k - 3 to 2^16 2^k + 3 in magnitude and at
    the int32 ends (the differing sets of the clamp's mutants: only a corrupted state gets
    there), started, the inclination known: three updates, state and results compared."""
    limit = original.manifest["kernels"]["disturbance"]["thresholds"]["average"]["values"][1]
    values = [sign * (limit + d) for sign in (1, -1) for d in range(-3, 4)] + [2**31 - 1, -(2**31)]
    states = [{"field_avg": f, "incl_avg": i, "started": 1, "incl_started": 1, "inclination_ref": 8000}
              for f in values for i in (values[0], f, -f if f > -(2**31) else 0)]
    mag, acc = [(4000, 0, 7000), (9000, 0, 0), (-3000, 200, -5000)], [(0, 0, -8192)] * 3
    return _disturbance_from_states(original, states, mag, acc) == _disturbance_from_states(mutant, states, mag, acc)


def _disturbance_every_reference(original: Library, mutant: Library) -> bool:
    """set_reference for every uint16 field and gravity reference (each threshold product's
    whole domain), from a busy state: the state bytes compared."""
    def thresholds(library: Library) -> bytes:
        buffer, c = _disturbance_state(library)
        set_reference = getattr(library.lib, c_function_name(c["set_reference"]))
        seen = bytearray()
        for value in range(65536):
            set_reference(buffer.pointer, value, 65535 - value, value % 7 - 3)
            seen += bytes(library.ffi.buffer(buffer.raw))
        return bytes(seen)

    return thresholds(original) == thresholds(mutant)


def _frame_statuses(library: Library, cases) -> list[int]:
    """<prefix>_frame_check on each (CalParams, kind)."""
    from ..bindings.api import cal_params_struct

    check = getattr(library.lib, c_function_name(library.manifest["kernels"]["frame"]["c"]["check"]))
    prefix = library.manifest["prefix"]
    return [int(check(cal_params_struct(library.ffi, p, prefix=prefix), kind)) for p, kind in cases]


def _frame_accel(matrix, shift: int):
    from ..design.calibration.kernel import METHOD_CODES, CalParams

    return CalParams(shift=shift, method=METHOD_CODES["accel_six_position"], offset=(256, -512, 1024),
                     matrix=tuple(int(v) for v in matrix))


def _frame_accel_cases(library: Library, diagonals, cross_terms=(0,)) -> list:
    """Accelerometer structs for every shift: each row's diagonal in turn from `diagonals`
    (a function of the shift), the other rows nominal, each off-diagonal term from
    `cross_terms` (a function of the row's diagonal) in turn."""
    limits = library.manifest["kernels"]["frame"]["accelerometer_limits"]
    kind = library.manifest["kernels"]["frame"]["kinds"]["ACCEL"]["value"]
    cases = []
    for shift in range(16):
        nominal = min(32767, round(limits["nominal_gain"] * (1 << (15 - shift))))
        for row in range(3):
            for d in diagonals(shift):
                for position in range(6):
                    for m in (cross_terms(d) if callable(cross_terms) else cross_terms):
                        matrix = [nominal, 0, 0, 0, nominal, 0, 0, 0, nominal]
                        matrix[4 * row] = d
                        matrix[[1, 2, 3, 5, 6, 7][position]] = m
                        cases.append((_frame_accel(matrix, shift), kind))
    return cases


def _frame_small_diagonals(original: Library, mutant: Library) -> bool:
    """The differing set of `diagonal <= 0`'s mutants (a diagonal of 0 or 1), with -2..2
    around it, every shift, each row: a gain d 2^shift <= 2^15 is far below the gain limit
    either way. Statuses compared."""
    cases = _frame_accel_cases(original, lambda shift: range(-2, 3))
    return _frame_statuses(original, cases) == _frame_statuses(mutant, cases)


def _frame_gain_bounds_unreachable(original: Library, mutant: Library) -> bool:
    """No diagonal 1..32767 and shift 0..15 give a gain d 2^shift within 1 of either gain
    limit (exhaustive), which holds every value where the mutants decide differently; and
    the nearest gains each side of each limit, every shift and row: statuses compared."""
    low, high = original.manifest["kernels"]["frame"]["thresholds"]["gain"]["values"]
    near = {low - 1, low, low + 1, high - 1, high, high + 1}
    if any((d << shift) in near for shift in range(16) for d in range(1, 32768)):
        return False

    def diagonals(shift):
        values = {v for bound in (low, high) for v in (bound >> shift, (bound >> shift) + 1)}
        return sorted(v for v in values if 1 <= v <= 32767)

    cases = _frame_accel_cases(original, diagonals)
    return _frame_statuses(original, cases) == _frame_statuses(mutant, cases)


def _frame_cross_bound_never_met(original: Library, mutant: Library) -> bool:
    """|m| 2^16 = cross_q d has no solution with d <= 32767 for an odd cross_q (it would
    need 2^16 | d), checked exhaustively; and terms at the limit and one above, for the
    diagonals the gain limits accept: statuses compared."""
    cross_q = original.manifest["kernels"]["frame"]["accelerometer_limits"]["cross_q16"]
    if any(((cross_q * d) >> 16) << 16 == cross_q * d for d in range(1, 32768)):
        return False
    low, high = original.manifest["kernels"]["frame"]["thresholds"]["gain"]["values"]

    def diagonals(shift):
        return range(-(-low >> shift), min(high >> shift, 32767) + 1, 151)

    cases = _frame_accel_cases(original, diagonals, lambda d: ((cross_q * d) >> 16, ((cross_q * d) >> 16) + 1))
    return _frame_statuses(original, cases) == _frame_statuses(mutant, cases)


def _frame_entries_beyond_the_clamp(original: Library, mutant: Library) -> bool:
    """An alignment entry at every magnitude from 2^14 - 1 to 2^14 + 6 and far beyond
    (either sign, every place, the others a rotation's): a column holding |v| >= 2^14 + 1
    misses 2^28 by >= 2^15 + 1, so the orthonormality test refuses it whatever the clamp did.
    Statuses compared; and two such entries in one struct."""
    from ..design.calibration.kernel import METHOD_CODES, CalParams

    kind = original.manifest["kernels"]["frame"]["kinds"]["ALIGNMENT"]["value"]
    one = 1 << 14
    magnitudes = [*range(one - 1, one + 7), 20000, 32767]
    cases = []
    for place, magnitude, sign in itertools.product(range(9), magnitudes, (1, -1)):
        for other in (None, (place + 4) % 9):
            matrix = [one, 0, 0, 0, one, 0, 0, 0, one]
            matrix[place] = sign * magnitude
            if other is not None:
                matrix[other] = -sign * magnitude
            cases.append((CalParams(shift=1, method=METHOD_CODES["alignment"], offset=(0, 0, 0), matrix=tuple(matrix)),
                          kind))
    cases += [(CalParams(shift=1, method=METHOD_CODES["alignment"], offset=(0, 0, 0), matrix=(-32768,) * 9), kind)]
    return _frame_statuses(original, cases) == _frame_statuses(mutant, cases)


def _frame_inner_loop_starts_at_the_outer_index(original: Library, mutant: Library) -> bool:
    """The dot products' inner loop runs from j = i (so not at all for i = 3), and the
    rotations around the accepted set give the same statuses."""
    return _text_holds(mutant, "frame", "        for (j = i; j < 3u; j++) {\n") \
        and _frame_rotations_near_the_limit(original, mutant)


def _frame_method_codes_beyond_the_count(original: Library, mutant: Library) -> bool:
    """Each kind's accepted struct with every method code from METHOD_COUNT - 1 to 255."""
    from ..design.calibration.kernel import METHOD_COUNT, CalParams, identity_params

    base = identity_params()
    cases = [(CalParams(shift=base.shift, method=method, offset=base.offset, matrix=base.matrix), kind)
             for method in range(METHOD_COUNT - 1, 256) for kind in (0, 1, 2, 3, 255)]
    return _frame_statuses(original, cases) == _frame_statuses(mutant, cases)


def _frame_sensor_codes(original: Library, mutant: Library) -> bool:
    """lc_frame_alignment_sensor for every sensor code and three alignments: output bytes."""
    from ..bindings.api import cal_params_struct
    from ..design.calibration.kernel import CalParams

    def outputs(library: Library) -> bytes:
        c = library.manifest["kernels"]["frame"]["c"]
        function, prefix = getattr(library.lib, c_function_name(c["alignment_sensor"])), library.manifest["prefix"]
        out = library.ffi.new(f"{prefix}_cal_params_t *")
        seen = bytearray()
        for matrix in ((16384, 0, 0, 0, 16384, 0, 0, 0, 16384), (-32768, 32767, -1, 0, 1, 2, 3, 4, 5),
                       (16000, -3000, 2000, 3100, 15900, -800, -1900, 1200, 16100)):
            p = CalParams(shift=1, method=7, offset=(0, 0, 0), matrix=matrix)
            for sensor in range(256):
                function(cal_params_struct(library.ffi, p, prefix=prefix), sensor, out)
                seen += bytes(library.ffi.buffer(out))
        return bytes(seen)

    return outputs(original) == outputs(mutant)


def _frame_rotations_near_the_limit(original: Library, mutant: Library) -> bool:
    """Alignments around what the frame check accepts: 20 000 quantised rotations of random
    axes and angles up to 1.2 x the limit (uniform in the angle), each also with a random
    entry +-1 and +-40, and mirrored (a row negated): statuses compared."""
    from scipy.spatial.transform import Rotation

    from ..design.calibration.kernel import METHOD_CODES, CalParams

    frame = original.manifest["kernels"]["frame"]
    kind, limit = frame["kinds"]["ALIGNMENT"]["value"], frame["alignment_limits"]["max_alignment_deg"]
    rng = np.random.default_rng(10)
    n = 20_000
    axes = rng.normal(size=(n, 3))
    angles = np.radians(rng.uniform(0.0, 1.2 * limit, n))
    rotations = Rotation.from_rotvec(axes / np.linalg.norm(axes, axis=1)[:, None] * angles[:, None]).as_matrix()
    entries = np.floor(rotations.reshape(n, 9) * (1 << 14) + 0.5).astype(np.int64)
    nudged = entries.copy()
    nudged[np.arange(n), rng.integers(0, 9, n)] += rng.choice([-40, -1, 1, 40], n)
    mirrored = entries.copy()
    mirrored[np.arange(n)[:, None], 3 * rng.integers(0, 3, n)[:, None] + np.arange(3)] *= -1
    cases = [(CalParams(shift=1, method=METHOD_CODES["alignment"], offset=(0, 0, 0), matrix=tuple(int(v) for v in m)),
              kind) for m in np.concatenate([entries, nudged, mirrored])]
    return _frame_statuses(original, cases) == _frame_statuses(mutant, cases)


def _disturbance_products_zero(original: Library, mutant: Library) -> bool:
    """The differing set of the sign tests in the reduction (a product exactly 0): pairs
    with a zero dot product, a zero cross product, a zero vector, and random ones."""
    return _same_disturbance_outputs(original, mutant, *_disturbance_vector_pairs(74, 20_000))


def _disturbance_left_half_and_range(original: Library, mutant: Library) -> bool:
    """atan2_32's range for x >= 0 (never 32766 .. 32768), and the detector on fields above
    and below the horizontal (random, axes, zero vectors): every output field equal."""
    return _atan2_32_right_half(original, mutant) and _disturbance_products_zero(original, mutant)


def _heading_at_the_reduction_and_on_the_axes(original: Library, mutant: Library) -> bool:
    """lc_heading on the pairs of verify/heading_edges.py (the final pair at every bit length
    15..22, and with east or north exactly 0, every sign) and 20 000 random pairs: every
    output field compared."""
    from .heading_edges import axis_pairs, reduction_pairs

    rng = np.random.default_rng(64)
    cases = [reduction_pairs(), axis_pairs(),
             (rng.integers(-32768, 32768, (20_000, 3)), rng.integers(-32768, 32768, (20_000, 3)))]
    for mag, acc in cases:
        a, b = original.heading.process(mag, acc), mutant.heading.process(mag, acc)
        if not all(np.array_equal(a[f], b[f]) for f in Heading.FIELDS):
            return False
    return True


def _function_text(library: Library, stem: str, name: str) -> str:
    """The text of function `name` ({p} for the prefix) in <prefix>_<stem>.c: from its
    signature line to the first line that is a lone `}`."""
    text = _source(library, stem)
    name = name.replace("{p}", library.manifest["prefix"])
    start = text.find(f" {name}(")
    start = text.rfind("\n", 0, start) + 1 if start >= 0 else -1
    end = text.find("\n}\n", start)
    return text[start:end + 3] if start >= 0 and end >= 0 else ""


def _cal3d_online_int32_ties(original: Library, mutant: Library) -> bool:
    """Symbolic, on both texts: the mutant's <prefix>_cal3d_online_int32 is the original's
    with one clamp made non-strict or its bound moved one inward (the four listed changes), so
    it decides differently only at v = 2^31 - 1 (or -(2^31 - 1)), where the clamp's constant
    and the cast give the same value."""
    body = _function_text(original, "cal3d_online", "{p}_cal3d_online_int32")
    forms = [body.replace(a, b) for a, b in (
        ("(v > 2147483647LL)", "(v >= 2147483647LL)"), ("(v > 2147483647LL)", "(v > 2147483646LL)"),
        ("(v < -2147483647LL)", "(v <= -2147483647LL)"), ("(v < -2147483647LL)", "(v < -2147483646LL)"))]
    return "r = (int32_t)v;" in body and _function_text(mutant, "cal3d_online", "{p}_cal3d_online_int32") in forms


# --- cal3d: the least-squares basis table of <prefix>_cal3d_fit ------------------------------------

_BASIS_TABLE = re.compile(r"static const \w+_cal_basis_t table\[10\] = \{\n(.*?)\n    \};", re.S)
_LITERAL = re.compile(r"-?\d+")


def _basis_rows(text: str) -> list[list[int]]:
    """The basis table's rows as their 14 literals: terms, the 3 x 3 exponents, the 3 signs, the format."""
    match = _BASIS_TABLE.search(text)
    rows = [[int(v) for v in _LITERAL.findall(line)] for line in match.group(1).splitlines()] if match else []
    return rows if rows and all(len(row) == 14 for row in rows) else []


def _unread_or_same_sign(before: list[int], after: list[int]) -> bool:
    """Whether a row changed only where lc_cal_num's Gram entries cannot see it: an exponent or a
    sign of a term beyond the row's count (never read), or a read sign keeping its sign."""
    if before[0] != after[0] or before[13] != after[13]:
        return False
    terms = before[0]
    for i in range(1, 13):
        slot = (i - 1) // 3 if i < 10 else i - 10
        if before[i] == after[i] or slot >= terms:
            continue
        if i < 10 or (before[i] > 0) != (after[i] > 0) or (before[i] < 0) != (after[i] < 0):
            return False
    return True


def _basis_table_sites() -> tuple[str, ...]:
    """describe() of every mutant of the basis table (codegen/templates/cal3d.c.in) that
    _unread_or_same_sign admits."""
    from ..codegen.render import load_template
    from .mutate import find_mutants

    match = _BASIS_TABLE.search(load_template("cal3d.c.in").replace("{{p}}", "lc"))
    text = "void f(void)\n{\n" + match.group(0) + "\n}\n"
    sites = []
    for m in find_mutants("table.c", text):
        before, after = _basis_rows(text), _basis_rows(m.apply(text))
        if before and after and all(_unread_or_same_sign(b, a) for b, a in zip(before, after)):
            sites.append(m.describe(text))
    return tuple(sites)


def _cal3d_basis_unread_or_same_sign(original: Library, mutant: Library) -> bool:
    """Symbolic, on both texts: the mutant's basis table is the original's with one literal
    changed where _unread_or_same_sign admits it, lc_cal3d_fit copies its rows whole, and
    lc_cal_num.c reads a basis function's exponents and signs only in the Gram entry, for the
    terms below its count, and its signs only through the sign of their product."""
    before, after = _basis_rows(_source(original, "cal3d")), _basis_rows(_source(mutant, "cal3d"))
    num = _source(mutant, "cal_num")
    gram = _function_text(mutant, "cal_num", "{p}_cal_num_gram_entry")
    return (len(before) == len(after) == 10 and sum(b != a for b, a in zip(before, after)) == 1
            and all(_unread_or_same_sign(b, a) for b, a in zip(before, after))
            and "basis[size] = table[i];" in _source(mutant, "cal3d")
            and num.count("->sign[") == 2 and num.count("->exponent[") == 6
            and "for (s = 0u; s < (uint32_t)a->terms; s++) {" in gram
            and "for (t = 0u; t < (uint32_t)b->terms; t++) {" in gram
            and "if (((int32_t)a->sign[s] * (int32_t)b->sign[t]) < 0) {" in gram)


# Q eigenvalues (trace 3) of the shapes the fit admits at its edges: the sphere, det Q just
# above 1/16 (the smallest eigenvalue there is the smallest any admitted Q has, 4 det / 9 at
# least), and one eigenvalue near 1/36 with two equal
CAL3D_SHAPES = ((1.0, 1.0, 1.0), (2.44, 0.5, 0.06), (2.38, 0.58, 0.04), (0.03, 1.485, 1.485), (1.9, 1.05, 0.05))


def _cal3d_fit_effects(library: Library) -> list[bytes]:
    """<prefix>_cal3d_finish on 600 samples of an ellipsoid of each CAL3D_SHAPES (rotated,
    moved by up to 300 counts, fields of 40 and 2000 counts and the largest within int16),
    each model and radius 1, 8192, 16384: status, params and report bytes."""
    ffi, lib, prefix = library.ffi, library.lib, library.manifest["prefix"]
    init, add, finish = (getattr(lib, f"{prefix}_cal3d_{name}") for name in ("init", "add", "finish"))
    rng = np.random.default_rng(36)
    out = []
    for eigen in CAL3D_SHAPES:
        rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        axes = 1 / np.sqrt(np.array(eigen))                      # semi-axes for k = 1
        for field in (40.0, 2000.0, 32000.0 / axes.max()):
            u = rng.normal(size=(600, 3))
            u /= np.linalg.norm(u, axis=1, keepdims=True)
            points = np.round((u * axes * field) @ rotation.T + rng.uniform(-300, 300, 3))
            state = ffi.new(f"{prefix}_cal3d_t *")
            init(state)
            for p in np.clip(points, -32768, 32767).astype(int).tolist():
                add(state, ffi.new("int16_t[3]", p))
            for model, radius in itertools.product((4, 7, 10), (1, 8192, 16384)):
                params = ffi.new(f"{prefix}_cal_params_t *")
                report = ffi.new(f"{prefix}_cal3d_report_t *")
                status = finish(state, model, radius, params, report)
                out.append(bytes([status]) + bytes(ffi.buffer(params)) + bytes(ffi.buffer(report)))
    return out


def _cal3d_fits_agree(original: Library, mutant: Library) -> bool:
    return _cal3d_fit_effects(original) == _cal3d_fit_effects(mutant)


def _cal3d_fit_holds(*lines: str):
    """A symbolic check: the mutant's <prefix>_cal3d_fit holds every one of `lines` ({P} the
    prefix) once - the statements the listing's reason rests on."""
    def check(original: Library, mutant: Library) -> bool:
        fit = _function_text(mutant, "cal3d", "{p}_cal3d_fit")
        upper = mutant.manifest["prefix"].upper()
        return bool(fit) and all(fit.count(line.replace("{P}", upper)) == 1 for line in lines)
    return check


ONLINE_RADIUS = 8192


def _online_ellipsoid(n: int, seed: int) -> np.ndarray:
    """n samples of an ellipsoid (centre (300, -200, 100), semi-axes 6000, 5500, 6500 counts)."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    return np.round(np.array([300, -200, 100]) + d * np.array([6000, 5500, 6500])).astype(np.int16)


def _online_effects(library: Library, edits, max_step: int = 1) -> list[bytes]:
    """For each edit: <prefix>_cal3d_online_init(8192, max_step, ellipsoid 10) on memory of
    0xA5 bytes, 1500 ellipsoid samples through add (a refit whenever it is due), then
    edit(state) and a refit, and 300 more samples through add (refitting when due): the
    state and the 64 bytes after it, the report and every return value, as bytes."""
    prefix, ffi, lib = library.manifest["prefix"], library.ffi, library.lib
    state_type, report_type = f"{prefix}_cal3d_online_t", f"{prefix}_cal3d_online_report_t"
    add, refit = getattr(lib, f"{prefix}_cal3d_online_add"), getattr(lib, f"{prefix}_cal3d_online_refit")
    samples = _online_ellipsoid(1800, 1)
    effects = []
    for edit in edits:
        size = ffi.sizeof(state_type) + 64
        memory = ffi.new("uint8_t[]", size)
        ffi.memmove(memory, b"\xa5" * size, size)
        state = ffi.cast(f"{state_type} *", memory)
        report = ffi.new(f"{report_type} *")
        returns = [getattr(lib, f"{prefix}_cal3d_online_init")(state, ONLINE_RADIUS, max_step, 10)]
        for k, raw in enumerate(samples):
            if k == 1500:
                edit(state)
                returns.append(refit(state, report))
            if add(state, ffi.new("int16_t[3]", [int(v) for v in raw])) != 0:
                returns.append(refit(state, report))
        effects.append(bytes(ffi.buffer(memory)) + bytes(ffi.buffer(report)) + bytes(returns))
    return effects


def _online_offsets_at_the_int32_edges(original: Library, mutant: Library) -> bool:
    """Refits and adds of states whose adopted offsets sit at the int32 edges (each axis in
    turn, all three, both signs), a step limit of 1 so that every blend step j = 1..8 is
    computed: the largest arguments <prefix>_cal3d_online_int32 can get (|round((n - c) /
    2)| <= 2^30 + 2^24 with c the edge and n the fit's offset): the same bytes."""
    edges = (-(2**31), -(2**31) + 1, 2**31 - 2, 2**31 - 1)

    def edit(offset):
        def apply(state):
            state.params.offset = list(offset)
            state.calibrated = 1
        return apply

    offsets = [tuple(e if k == axis else 0 for k in range(3)) for e in edges for axis in range(3)]
    offsets += [(e, e, e) for e in edges] + [(edges[0], edges[3], edges[1])]
    edits = [edit(o) for o in offsets]
    return _online_effects(original, edits) == _online_effects(mutant, edits)


def _online_has_a_flag(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's text: <prefix>_cal3d_online_has stores 1u -> 2u in `has`, and
    every call of it is compared with 0u."""
    text = _source(mutant, "cal3d_online").replace(mutant.manifest["prefix"], "{p}")
    calls = text.count("{p}_cal3d_online_has(")
    compared = len(re.findall(r"\{p\}_cal3d_online_has\([^()]*\) != 0u\)", text))
    return "        has = 2u;\n" in text and calls == compared + 1 and calls > 1


def _muldiv_stores_its_result(library: Library) -> bool:
    """Symbolic: <prefix>_cal_num_muldiv stores *result (0) at its top level before the test
    that decides success, and its one return is at the end: every call writes its result."""
    muldiv = _function_text(library, "cal_num", "{p}_cal_num_muldiv")
    store, test = muldiv.find("\n    *result = 0;\n"), muldiv.find("\n    if ((c > 0) && (hi < d)) {\n")
    return 0 <= store < test and muldiv.count("return") == 1 and muldiv.count("*result = ") == 3


def _online_ratio_always_written(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's texts: <prefix>_cal_num_muldiv stores *result (0) at its top
    level before the test that decides success (its one return is at the end), and the
    error's ratio is read only after that call returned success; and the refits of
    _online_effects give the same bytes."""
    prefix = mutant.manifest["prefix"]
    error = _function_text(mutant, "cal3d_online", "{p}_cal3d_online_error")
    reads = error.count("ratio")
    return (_muldiv_stores_its_result(mutant) and "    int64_t ratio = 1;\n" in error and reads == 4
            and f"if (({prefix}_cal_num_muldiv(total, 4294967296LL, " in error
            and "&ratio)\n         != 0u) && (ratio >= 0)) {\n" in error
            and "const uint64_t root = " + f"{prefix}_cal_num_isqrt((uint64_t)ratio);" in error
            and _online_effects(original, [lambda state: None]) == _online_effects(mutant, [lambda state: None]))


def _online_error_saturation_at_none(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's text: error starts as ERROR_NONE (65535) and `root <=
    65535` stores root only where `root < 65535` does, or at root = 65535: the same value."""
    upper = mutant.manifest["prefix"].upper()
    error = _function_text(mutant, "cal3d_online", "{p}_cal3d_online_error")
    return (f"    uint16_t error = {upper}_CAL3D_ERROR_NONE;\n" in error and error.count("error = ") == 2
            and f"#define {upper}_CAL3D_ERROR_NONE 65535u" in _source(mutant, "cal3d_online")
            and f"        if (root <= (uint64_t){upper}_CAL3D_ERROR_NONE) {{\n            error = (uint16_t)root;\n"
            in error)


def _stores_the_same_on_a_tie(stem: str, function: str, block: str):
    """A check for `if (a > b) { b = a; }` made `>=` (or `<=`): the mutant's function holds
    `block` (the comparison and its one assignment) once: at a == b it stores the value b
    already holds (symbolic)."""
    def check(original: Library, mutant: Library) -> bool:
        return _function_text(mutant, stem, function).count(block) == 1
    return check


def store_tie_equivalent(stem: str, function: str, changes: tuple[str, ...], blocks: tuple[str, ...],
                         reason: str) -> Equivalent:
    """A running extreme's comparison made non-strict: listed with _stores_the_same_on_a_tie
    for each of its mutated `blocks`."""
    return Equivalent(stem, function, changes, reason,
                      "symbolic (the mutant's function holds the comparison and its one assignment once)",
                      lambda original, mutant: any(_stores_the_same_on_a_tie(stem, function, block)(original, mutant)
                                                   for block in blocks))


def box_tie_equivalent(stem: str, function: str, low: str, high: str, indent: int = 8) -> Equivalent:
    """A running box's `if (raw[i] < state->low[i]) { state->low[i] = raw[i]; }` (and the
    high end's `>`) made non-strict: a store_tie_equivalent."""
    pad = " " * indent
    blocks = tuple(f"{pad}if (raw[i] {op} state->{end}[i]) {{\n{pad}    state->{end}[i] = raw[i];\n{pad}}}\n"
                   for op, end in (("<=", low), (">=", high)))
    return store_tie_equivalent(
        stem, function, (f"if (raw[i] [< -> <=] state->{low}[i]) {{", f"if (raw[i] [> -> >=] state->{high}[i]) {{"),
        blocks,
        "decides differently only when the sample equals the box's end, where it stores the value the end holds")


def _online_shift_difference_within_15(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's text: <prefix>_cal3d_online_at is called only by the blend,
    with `from` one of two shifts masked by `& 15u` and `to` the larger of them, so d = to -
    from is 0..15 and `d <= 16u` decides as `d <= 15u`."""
    prefix = mutant.manifest["prefix"]
    blend = _function_text(mutant, "cal3d_online", "{p}_cal3d_online_blend")
    return (_source(mutant, "cal3d_online").count(f"{prefix}_cal3d_online_at(") == 3
            and blend.count(f"{prefix}_cal3d_online_at(") == 2
            and "    const uint32_t from_cur = (uint32_t)cur->shift & 15u;\n" in blend
            and "    const uint32_t from_next = (uint32_t)next->shift & 15u;\n" in blend
            and "    uint32_t shift = from_cur;\n" in blend
            and "    if (from_next > shift) {\n        shift = from_next;\n    }\n" in blend
            and blend.count("shift = ") == 3
            and f"{prefix}_cal3d_online_at(cur->matrix[i], from_cur, shift);" in blend
            and f"{prefix}_cal3d_online_at(next->matrix[i], from_next, shift);" in blend)


def _online_top_axis_is_not_zero(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's text: the sign test of v[face] sits inside `if (top != 0u)`
    with top = mag[face] = |v[face]|, so v[face] != 0 there and `<= 0` (or `< 1`) decides as
    `< 0`."""
    bin_text = _function_text(mutant, "cal3d_online", "{p}_cal3d_online_bin")
    prefix = mutant.manifest["prefix"]
    top, guard = bin_text.find("        const uint32_t top = mag[face];\n"), bin_text.find("        if (top != 0u) {\n")
    sign = max(bin_text.find("        if (v[face] <= 0) {\n"), bin_text.find("        if (v[face] < 1) {\n"))
    return (f"        mag[i] = {prefix}_magnitude32(v[i]);\n" in bin_text and 0 <= top < guard < sign
            and bin_text.count("top") == 3 and bin_text.count("v[face]") == 1)


def _online_error_scans_after_the_fresh_bits_are_cleared(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's text and the manifest's struct: the error and the change are
    called only by the refit, after its loop that clears fresh[], and fresh[] is the member
    right after filled[3], so the extra bin 96 tests bit 0 of fresh[0], which is 0 there; and
    refits of states with every fresh bit set give the same bytes."""
    prefix = mutant.manifest["prefix"]
    text = _source(mutant, "cal3d_online")
    refit = _function_text(mutant, "cal3d_online", "{p}_cal3d_online_refit")
    clear = refit.find("        state->fresh[i] = 0u;\n")
    calls = [f"{prefix}_cal3d_online_error(state", f"{prefix}_cal3d_online_change(state"]
    cdef = " ".join(mutant.manifest["kernels"]["calibration3d"]["c"]["cdef"])
    layout = "uint32_t filled[3]; uint32_t fresh[3];" in cdef

    def every_fresh_bit(state):
        state.fresh = [0xFFFFFFFF, 0xFFFFFFFF, 0xFFFFFFFF]

    return (layout and clear >= 0 and all(text.count(c) == refit.count(c) > 0 and refit.find(c) > clear for c in calls)
            and _online_effects(original, [every_fresh_bit]) == _online_effects(mutant, [every_fresh_bit]))


def _minmax_finishes(library: Library) -> bytes:
    """<prefix>_cal_minmax_finish on a grid of states set field by field: x and y spans of
    -2, 0, 1, 2, 3, 17, 1000, 40000, 65535 (negative: a corrupted box), z spans of the same
    and at the level check's threshold (4 z^2 = x span * y span) -1, 0, +1, 2 and 3 axes,
    radius 0, 1 and 8192, counts 3 and 4, the z offset 0 or the z level (V = 0): every
    status and params struct (zeroed before each call), as bytes."""
    prefix, ffi, lib = library.manifest["prefix"], library.ffi, library.lib
    finish = getattr(lib, f"{prefix}_cal_minmax_finish")
    state, params = ffi.new(f"{prefix}_cal_minmax_t *"), ffi.new(f"{prefix}_cal_params_t *")
    zero = bytes(ffi.sizeof(params[0]))
    spans = (-2, 0, 1, 2, 3, 17, 1000, 40000, 65535)
    out = bytearray()
    for sx, sy in itertools.product(spans, spans):
        top = math.isqrt(max(sx * sy, 0)) // 2
        for sz in sorted({*spans, top - 1, top, top + 1}):
            lo = [-32768 if s >= 0 else 100 for s in (sx, sy, sz)]
            state.min, state.max = lo, [a + s for a, s in zip(lo, (sx, sy, sz))]
            for axes, radius, count, level in itertools.product((2, 3), (0, 1, 8192), (3, 4), (False, True)):
                state.count = count
                state.z_offset = (2 * lo[2] + sz) * 128 if level else 0
                ffi.memmove(params, zero, len(zero))
                out += bytes([finish(state, axes, radius, params)]) + bytes(ffi.buffer(params))
    return bytes(out)


def _minmax_finishes_agree(original: Library, mutant: Library) -> bool:
    return _minmax_finishes(original) == _minmax_finishes(mutant)


def _minmax_quantise_writes(original: Library, mutant: Library) -> bool:
    """Symbolic: <prefix>_cal_num_quantise stores *shift (0) first and entry[0..count-1] where
    it returns success, the finish reads shift and entry only then; and the finishes agree."""
    quantise = _function_text(mutant, "cal_num", "{p}_cal_num_quantise")
    finish = _function_text(mutant, "cal_fit", "{p}_cal_minmax_finish")
    first = quantise.find("{\n    uint8_t found = 0u;\n    uint32_t s;\n    *shift = 0u;\n")
    success = "            if (fits != 0u) {\n                for (i = 0u; i < count; i++) {\n"
    return (first >= 0 and quantise.count(success) == 1 and "entry[i] = candidate[i];" in quantise
            and finish.count("&shift, entry) == 0u) {\n                status = ") == 1
            and _minmax_finishes_agree(original, mutant))


def _minmax_ordered_0_assigned(original: Library, mutant: Library) -> bool:
    """Symbolic: in the min/max finish, ordered[] is read only by the quantise call, and
    ordered[0] = gain[0] comes after the declaration and before that call; and the finishes
    agree."""
    finish = _function_text(mutant, "cal_fit", "{p}_cal_minmax_finish").replace(mutant.manifest["prefix"], "{p}")
    declared = finish.find("            int64_t ordered[4] = { 1 };\n")
    assigned = finish.find("            ordered[0] = gain[0];\n")
    read = finish.find("{p}_cal_num_quantise(ordered, 4u, &shift, entry)")
    return (0 <= declared < assigned < read and finish.count("ordered") == 5
            and _minmax_finishes_agree(original, mutant))


def k_total_limit_at_the_wrap(limit: str, guard: str):
    """A check for a K_TOTAL guard that differs from the original's only at k_total = 2^48 (the
    define `limit`, the guard's comparison `guard`, {P} the prefix). Symbolic, on the mutant's
    text: the define and the guard as given, the define's one use; at k_total = 2^48 the root's
    argument (uint64_t)k_total << 16 is 2^64, i.e. 0: root 0, the scale's muldiv by 0 fails
    (c > 0 is its test) and clears ok, which makes the status ERR_RANGE with nothing between
    that could reset ok or the status."""
    return partial(_k_total_wrap_holds, limit, guard)


def _k_total_wrap_holds(limit: str, guard: str, original: Library, mutant: Library) -> bool:
    upper = mutant.manifest["prefix"].upper()
    text = _source(mutant, "cal_fit")
    fit = _function_text(mutant, "cal_fit", "{p}_cal_fit_map").replace(mutant.manifest["prefix"], "{p}")
    root = fit.find("const uint64_t root = {p}_cal_num_isqrt((uint64_t)k_total << 16U) & 0xFFFFFFFFU;\n")
    scale = fit.find("scale = {p}_cal_num_md((int64_t)radius * {P}_CAL_FIT_Q24, 65536, (int64_t)root, &ok);\n"
                     .replace("{P}", upper))
    refuse = fit.find("if ((ok == 0u) || (fits == 0u)) {\n                    status = {P}_CAL_ERR_RANGE;"
                      .replace("{P}", upper))
    other = fit.find("            } else {\n", scale)         # radius 0: the other branch
    gains = fit.find(f"            if (status == {upper}_CAL_OK) {{\n                int64_t gain[4];\n", other)
    between = fit[scale:other] + fit[gains:refuse]
    return (f"#define {upper}_CAL_FIT_K_TOTAL_LIMIT {limit}\n" in text
            and f"if ((ok == 0u) || {guard.replace('{P}', upper)}) {{\n" in fit
            and text.count(f"{upper}_CAL_FIT_K_TOTAL_LIMIT") == 2 and 0 <= root < scale < other < gains < refuse
            and "ok = 1" not in between and "status = " not in between
            and "    if ((c > 0) && (hi < d)) {\n" in _function_text(mutant, "cal_num", "{p}_cal_num_muldiv"))


def _fit_map_ok_is_a_flag(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's texts: in <prefix>_cal_fit_map every use of ok is its
    declaration (= 2u), an assignment of 0u, a comparison with 0u or &ok passed on; in
    <prefix>_cal_num.c, where those pointers go (md and add, whose parameter is the only
    uint8_t *ok they take), every store through a *ok is 0u: so 1 and 2 are the same flag."""
    from .mutate import tokenize

    tokens = [t.text for t in tokenize(_function_text(mutant, "cal_fit", "{p}_cal_fit_map"))]
    num = _source(mutant, "cal_num")
    for i, token in enumerate(tokens):
        if token != "ok":
            continue
        after = tokens[i + 1:i + 3]
        if not (tokens[i - 1] == "&" or after in (["==", "0u"], ["!=", "0u"]) or after == ["=", "0u"]
                or (tokens[i - 1] == "uint8_t" and after == ["=", "2u"])):
            return False
    return num.count("*ok") == num.count("*ok = 0u;") + num.count("uint8_t *ok") and "&" in tokens


def _fit_map_runs(library: Library, cases) -> list:
    """<prefix>_cal_fit_map of the library on each (conic, box, zrange, sum_z, count,
    z_offset, radius): the status and the params struct's values."""
    from .cal_fit_map import FitMapHarness

    harness = FitMapHarness(library.directory)
    return [harness.raw(*case) for case in cases]


def _range_guard_cases() -> list:
    """Conics beyond each range guard of the conic (|A| >= 16, B >= 64, |C|, |D| >= 2^24
    counts, |E| >= 2^46 counts^2), one at a time and all at once, otherwise a circle of 2^11
    counts in a box that covers it; radius 0 and 8192."""
    q24, e = 1 << 24, -(1 << 30)
    conics = [(a, q24, 0, 0, e) for a in (1 << 28, -(1 << 28), (1 << 28) + 5)]
    conics += [(0, b, 0, 0, e) for b in (1 << 30, (1 << 30) + 1, (1 << 31))]
    conics += [(0, q24, c, d, e) for c, d in ((1 << 40, 0), (-(1 << 40), 0), (0, 1 << 40), (0, -(1 << 40)))]
    conics += [(0, q24, 0, 0, v) for v in (1 << 54, -(1 << 54), (1 << 54) + 3)]
    conics += [(1 << 28, 1 << 30, 1 << 40, 1 << 40, 1 << 54)]
    return [(conic, (-3000, 3000, -3000, 3000, 0, 0), 0, 0, 1, 0, radius) for conic in conics for radius in (0, 8192)]


def _fit_map_range_refusal_kept(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's text: the deleted store is the range guard's (its block
    holds only the empty statement then), det4 is initialised 0 and set only in the guard's
    else branch, and the centre divides by det4 through md, whose muldiv fails for c <= 0; and
    conics beyond each range guard give the original's statuses and params (the harness)."""
    upper = mutant.manifest["prefix"].upper()
    fit = _function_text(mutant, "cal_fit", "{p}_cal_fit_map")
    guard = fit.find(f"(e <= -{upper}_CAL_FIT_E_LIMIT)) {{\n        ;\n    }} else {{\n        det4 = (4 * b) - ")
    return (guard >= 0 and "    int64_t det4 = 0;\n" in fit and fit.count("det4 = ") == 2
            and fit.find("u0 = ") > guard and fit.count(", det4, &ok)") >= 4
            and "    if ((c > 0) && (hi < d)) {\n" in _function_text(mutant, "cal_num", "{p}_cal_num_muldiv")
            and _fit_map_runs(original, _range_guard_cases()) == _fit_map_runs(mutant, _range_guard_cases()))


def _mean_z_cases() -> list:
    """A circle of 2^11 counts in a box that covers it, radius 8192, with mean z values at and
    beyond +-2^23 (Q8), no samples (count 0: no mean), and ordinary ones."""
    circle = ((0, 1 << 24, 0, 0, -(1 << 30)), (-3000, 3000, -3000, 3000, 0, 0), 0)
    zs = [(sign * (1 << 15), 1) for sign in (1, -1)] + [(sign * ((1 << 23) + 1), 256) for sign in (1, -1)]
    zs += [(5, 0), (0, 0), (-12345, 7), (1 << 40, 3)]
    return [(*circle, sum_z, count, z_offset, 8192) for sum_z, count in zs for z_offset in (0, 1 << 23, -777)]


def _fit_map_cases() -> list:
    return _range_guard_cases() + _mean_z_cases()


def _fit_map_agree(original: Library, mutant: Library) -> bool:
    return _fit_map_runs(original, _fit_map_cases()) == _fit_map_runs(mutant, _fit_map_cases())


def _fit_map_mean_refusal_kept(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's text: k_total is initialised 0 and set only in the branch of
    a mean within range, and the root of k_total << 16 divides the scale (a root of 0 fails
    and clears ok); and the fit_map harness's mean cases agree."""
    fit = _function_text(mutant, "cal_fit", "{p}_cal_fit_map").replace(mutant.manifest["prefix"], "{p}")
    return ("                int64_t k_total = 0;\n" in fit and fit.count("k_total = ") == 2
            and "(uint64_t)k_total << 16U)" in fit and "65536, (int64_t)root, &ok);" in fit
            and _fit_map_agree(original, mutant))


def _axis_ratio_8_cases() -> list:
    """Conics of axis ratio 8 (the limit: 256 (1 + B)^2 = 4225 (4B - A^2)) for A from -4 to 4,
    both roots B, quantised and moved 0..2 LSB either way, with radius 0 (the thesis scale
    reads lambda_min): the smallest lambda_min a conic that passes the ratio check has."""
    q24, cases = 1 << 24, []
    for a in np.linspace(-4, 4, 33):
        disc = 16388.0 ** 2 - 1024 * (256 + 4225 * a * a)
        for root in ((16388 - disc ** 0.5) / 512, (16388 + disc ** 0.5) / 512) if disc >= 0 else ():
            for db in range(-2, 3):
                conic = (int(round(a * q24)), int(round(root * q24)) + db, 0, 0, -(1 << 30))
                cases.append((conic, (-30000, 30000, -30000, 30000, 0, 0), 0, 0, 1, 0, 0))
    return cases


def _fit_map_lambda_never_small(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's text: the change is lambda's own test or store (its block);
    and the harness's conics of axis ratio 8 give the original's outputs (each passing the ratio
    check has lambda_min >= 256 tr Q / 16900 >= 2^-6: about 2^18 in Q24)."""
    upper = mutant.manifest["prefix"].upper()
    fit = _function_text(mutant, "cal_fit", "{p}_cal_fit_map")
    forms = [f"if (lambda {test}) {{\n                    status = {upper}_CAL_ERR_NOT_ELLIPSE;\n"
             for test in ("< 0", "<= 1")] + ["if (lambda <= 0) {\n                    ;\n"]
    return (sum(fit.count(form) for form in forms) == 1
            and _fit_map_runs(original, _axis_ratio_8_cases()) == _fit_map_runs(mutant, _axis_ratio_8_cases()))


def _fit_map_quantise_writes(original: Library, mutant: Library) -> bool:
    """As _minmax_quantise_writes, for the ellipse's map: quantise stores *shift first and the
    entries where it succeeds; the map reads them only when `fits` is non-zero; and the
    harness's cases agree."""
    quantise = _function_text(mutant, "cal_num", "{p}_cal_num_quantise")
    fit = _function_text(mutant, "cal_fit", "{p}_cal_fit_map")
    return ("{\n    uint8_t found = 0u;\n    uint32_t s;\n    *shift = 0u;\n" in quantise
            and "entry[i] = candidate[i];" in quantise and "if ((ok == 0u) || (fits == 0u)) {" in fit
            and _fit_map_agree(original, mutant))


# The ellipse fit's basis (lc_cal_ellipse_finish): one term each, x^p y^q with sign +1, and the
# coefficient's format (xy, y^2, x, y, 1 | x^2).
ELLIPSE_BASIS_ROWS = (((1, 1), 24), ((0, 2), 24), ((1, 0), 16), ((0, 1), 16), ((0, 0), 8), ((2, 0), 0))


def _basis_row_changes(pq: tuple[int, int], fmt: int, last: bool) -> list[str]:
    """Mutant.describe() of every change to a sign, or to an exponent of the unused terms 2
    and 3, of one row `{ 1u, { { p, q, 0 }, { 0, 0, 0 }, { 0, 0, 0 } }, { 1, 0, 0 }, format },`
    (the last row without its comma)."""
    exponents = [f"{v}u" for v in (*pq, 0, 0, 0, 0, 0, 0, 0)]
    signs = ["1", "0", "0"]

    def row(e, s):
        return (f"{{ 1u, {{ {{ {', '.join(e[0:3])} }}, {{ {', '.join(e[3:6])} }}, {{ {', '.join(e[6:9])} }} }}, "
                f"{{ {', '.join(s)} }}, {fmt}u }}" + ("" if last else ","))

    changes = []
    for i in range(3, 9):
        changes.append(row(exponents[:i] + ["[0u -> 1u]"] + exponents[i + 1:], signs))
    for i, value in enumerate(signs):
        for new in (int(value) + 1, int(value) - 1):
            if new >= 0:
                changes.append(row(exponents, signs[:i] + [f"[{value} -> {new}]"] + signs[i + 1:]))
    return changes


def _ellipse_finishes(library: Library) -> bytes:
    """lc_cal_ellipse_finish after the samples of three level turns (hard and soft iron, a
    rotated ellipse), radius 0 and 8192: statuses and params as bytes."""
    prefix, ffi, lib = library.manifest["prefix"], library.ffi, library.lib
    out = bytearray()
    angles = np.linspace(0, 2 * np.pi, 120, endpoint=False)
    for cx, cy, ax, ay, tilt in ((300, -200, 9000, 7000, 0.3), (-4000, 2500, 5000, 11000, 1.2), (0, 0, 8000, 8000, 0)):
        x = cx + ax * np.cos(angles) * np.cos(tilt) - ay * np.sin(angles) * np.sin(tilt)
        y = cy + ax * np.cos(angles) * np.sin(tilt) + ay * np.sin(angles) * np.cos(tilt)
        state = ffi.new(f"{prefix}_cal_ellipse_t *")
        getattr(lib, f"{prefix}_cal_ellipse_init")(state)
        for xi, yi in zip(np.round(x).astype(int), np.round(y).astype(int)):
            getattr(lib, f"{prefix}_cal_ellipse_add")(state, ffi.new("int16_t[3]", [int(xi), int(yi), 40]))
        for radius in (0, 8192):
            params = ffi.new(f"{prefix}_cal_params_t *")
            out += bytes([getattr(lib, f"{prefix}_cal_ellipse_finish")(state, radius, params)])
            out += bytes(ffi.buffer(params))
    return bytes(out)


def _unused_basis_fields(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's texts: the basis's exponents and signs are read only by the
    Gram entry, which takes terms 0..terms-1 (every row of the ellipse's basis has terms = 1u)
    and a sign only through `sign * sign < 0`; and three turns' finishes agree."""
    num = _source(mutant, "cal_num")
    gram = _function_text(mutant, "cal_num", "{p}_cal_num_gram_entry")
    finish = _function_text(mutant, "cal_fit", "{p}_cal_ellipse_finish")
    rows = [line.strip() for line in finish.splitlines() if line.strip().startswith("{ ") and "u, { {" in line]
    return (num.count("->exponent[") == gram.count("->exponent[") == 6
            and num.count("->sign[") == gram.count("->sign[") == 2
            and "for (s = 0u; s < (uint32_t)a->terms; s++) {" in gram and "t < (uint32_t)b->terms; t++) {" in gram
            and "if (((int32_t)a->sign[s] * (int32_t)b->sign[t]) < 0) {" in gram
            and len(rows) == 6 and all(row.startswith("{ 1u, ") for row in rows)
            and _ellipse_finishes(original) == _ellipse_finishes(mutant))


def _ellipse_target_format_unread(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's texts: solve reads a basis row's format only as
    basis[i].format in its loop over i < last = size - 1, and the ellipse finish passes its
    six rows with size 6u, so the target's (the sixth row's) format is never read; and three
    turns' finishes agree."""
    num = _source(mutant, "cal_num")
    solve = _function_text(mutant, "cal_num", "{p}_cal_num_solve")
    finish = _function_text(mutant, "cal_fit", "{p}_cal_ellipse_finish")
    loop = solve[solve.find("for (i = 0u; i < last; i++) {"):]
    return (num.count(".format") == solve.count(".format") == loop.count("basis[i].format") == 1
            and "const uint32_t last = size - 1u;" in solve
            and ", basis, 6u, conic, &pivot, &expo_last);" in finish
            and _ellipse_finishes(original) == _ellipse_finishes(mutant))


def _ellipse_solve_outputs_unread(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's texts: the ellipse finish names pivot and expo_last only in
    their declarations and as solve's &pivot, &expo_last, and solve stores 0 through both
    before anything else reads or writes them; and three turns' finishes agree."""
    solve = _function_text(mutant, "cal_num", "{p}_cal_num_solve")
    finish = _function_text(mutant, "cal_fit", "{p}_cal_ellipse_finish")
    body = solve[solve.find("{"):]
    return (finish.count("pivot") == finish.count("expo_last") == 2
            and ", conic, &pivot, &expo_last);" in finish
            and body.find("*pivot") == body.find("*pivot = 0;") >= 0
            and body.find("*expo_last") == body.find("*expo_last = 0;") >= 0
            and _ellipse_finishes(original) == _ellipse_finishes(mutant))


# --- <prefix>_cal_num.c -------------------------------------------------------------------

def _one_form(stem: str, function: str, changes: tuple[tuple[str, str], ...]):
    """A check that the mutant's `function` is the original's with exactly one of `changes`
    (each an (old, new) text pair, {p} / {P} the prefix, found once in the original's
    function) made (symbolic)."""
    def check(original: Library, mutant: Library) -> bool:
        prefix = original.manifest["prefix"]
        body = _function_text(original, stem, function)
        pairs = [tuple(s.replace("{p}", prefix).replace("{P}", prefix.upper()) for s in pair) for pair in changes]
        forms = [body.replace(a, b) for a, b in pairs if body.count(a) == 1]
        return len(forms) == len(changes) and _function_text(mutant, stem, function) in forms
    return check


def _num_one_form(function: str, reason: str, sites: tuple[tuple[str, str, str], ...]) -> Equivalent:
    """A listing of <prefix>_cal_num.c sites (describe() text, old, new), checked by _one_form."""
    return Equivalent("cal_num", function, tuple(site[0] for site in sites), reason,
                      "symbolic (the mutant's function is the original's with exactly one of these changes)",
                      _one_form("cal_num", function, tuple(site[1:] for site in sites)))


def _changed_span(original: str, mutant: str) -> tuple[int, int]:
    """The span of the original's text the mutant replaced (common prefix and suffix cut off)."""
    start = len(os.path.commonprefix([original, mutant]))
    tail = len(os.path.commonprefix([original[start:][::-1], mutant[start:][::-1]]))
    return start, len(original) - tail


def _change_inside(original: Library, mutant: Library, stem: str, block: str) -> str | None:
    """The mutant's text of `block` when the one change the mutant made to <prefix>_<stem>.c
    lies inside `block` (found once in the original), else None."""
    text, changed = _source(original, stem), _source(mutant, stem)
    at = text.find(block)
    start, end = _changed_span(text, changed)
    if text.count(block) != 1 or not at <= start <= end <= at + len(block):
        return None
    return changed[at:len(changed) - (len(text) - at - len(block))]


NUM_CENTRE_CLAMP = ("        if (c > 32768) {            /* the caller checked it; stated for analysers */\n"
                    "            c = 32768;\n        } else if (c < -32768) {\n            c = -32768;\n        }")
_CLAMP_FORM = re.compile(r"if \(c (>=?) (\d+)\) \{[^\n]*\n\s*(?:c = (-?\d+))?;\n\s*\} else if \(c (<=?) -(\d+)\) "
                         r"\{\n\s*(?:c = -(\d+))?;\n\s*\}")


def _clamp_keeps_every_checked_centre(block: str) -> bool:
    """Evaluates the (mutated) clamp for every centre solve lets through, -32768..32768: each
    must come out unchanged."""
    form = _CLAMP_FORM.fullmatch(block.strip())
    if form is None:
        return False
    op_hi, k_hi, v_hi, op_lo, k_lo, v_lo = form.groups()
    for c in range(-32768, 32769):
        out = c
        if (c >= int(k_hi)) if op_hi == ">=" else (c > int(k_hi)):
            out = int(v_hi) if v_hi is not None else c
        elif (c <= -int(k_lo)) if op_lo == "<=" else (c < -int(k_lo)):
            out = -int(v_lo) if v_lo is not None else c
        if out != c:
            return False
    return True


def _num_centre_clamp_is_a_no_op(original: Library, mutant: Library) -> bool:
    """Symbolic and exhaustive: the mutant's one change lies in the re-centring's clamp of
    the centre; <prefix>_cal_num_recentre is called once, by solve, only after solve's
    range check (ERR_RANGE for any |centre| > 32768); and the mutated clamp, evaluated for
    every centre from -32768 to 32768, leaves each unchanged."""
    prefix = mutant.manifest["prefix"]
    block = _change_inside(original, mutant, "cal_num", NUM_CENTRE_CLAMP)
    solve = _function_text(mutant, "cal_num", "{p}_cal_num_solve")
    guard = ("        if ((centre[i] > 32768) || (centre[i] < -32768)) {\n"
             "            status = LC_CAL_ERR_RANGE;\n".replace("LC_", f"{prefix.upper()}_"))
    call = f"    if (status == {prefix.upper()}_CAL_OK) {{\n        {prefix}_cal_num_recentre(centred, nvar, centre);\n"
    return (block is not None and _source(mutant, "cal_num").count(f"{prefix}_cal_num_recentre(") == 2
            and 0 <= solve.find(guard) < solve.find(call) and _clamp_keeps_every_checked_centre(block))


NUM_BINOMIAL = re.compile(r"binomial\[5\]\[5\] = \{(.*?)\};", re.S)


def _num_binomial_entry_never_read(original: Library, mutant: Library) -> bool:
    """Symbolic: the mutant changes one entry of the re-centring's binomial table, at row e =
    0 or at column i >= e, and the table's one read is binomial[e][i] inside the loops e = 4
    .. 1 and i = 0 .. e - 1."""
    tables = [NUM_BINOMIAL.search(_source(lib, "cal_num")) for lib in (original, mutant)]
    if None in tables:
        return False
    entries = [[int(v) for v in re.findall(r"(\d+)u", t.group(1))] for t in tables]
    differ = [k for k, (a, b) in enumerate(zip(*entries)) if a != b]
    recentre = _function_text(mutant, "cal_num", "{p}_cal_num_recentre")
    loops = ("        for (e = 4u; e >= 1u; e--) {" in recentre and "for (i = 0u; i < e; i++) {" in recentre
             and recentre.find("for (i = 0u; i < e; i++) {") < recentre.find("binomial[e][i]"))
    same_elsewhere = (_source(original, "cal_num").replace(tables[0].group(0), "")
                      == _source(mutant, "cal_num").replace(tables[1].group(0), ""))
    return (len(entries[0]) == len(entries[1]) == 25 and len(differ) == 1 and same_elsewhere and loops
            and recentre.count("binomial[") == 2 and (differ[0] // 5 == 0 or differ[0] % 5 >= differ[0] // 5))


def _num_library(library: Library):
    """The library's <prefix>_cal_num.c (with <prefix>_cal.c) as a shared object (ctypes),
    built beside the library."""
    import ctypes
    import shutil

    from .harness import compile_shared

    prefix, src = library.manifest["prefix"], library.directory / "src"
    lib = compile_shared("cal_num", src / f"{prefix}_cal_num.c", [], [src / f"{prefix}_cal.c"], library.directory,
                         library.directory.parent / "equivalence-cal-num", shutil.which("gcc") or "gcc")
    lib_muldiv = getattr(lib, f"{prefix}_cal_num_muldiv")
    lib_muldiv.restype = ctypes.c_uint8
    lib_muldiv.argtypes = [ctypes.c_int64] * 3 + [ctypes.POINTER(ctypes.c_int64)]
    lib_store = getattr(lib, f"{prefix}_cal_num_store")
    lib_store.restype = None
    lib_store.argtypes = [ctypes.c_void_p, ctypes.c_uint8, ctypes.c_uint8, ctypes.POINTER(ctypes.c_int32),
                          ctypes.POINTER(ctypes.c_int16)]
    return lib_muldiv, lib_store


NUM_MULDIV_CASES = 40_000


def _num_muldiv_outputs(library: Library) -> list[tuple[int, int]]:
    """muldiv on NUM_MULDIV_CASES seeded draws: quotients with every pattern of 32-bit
    digits (0, 1, 2^32 - 2, 2^32 - 1, random) over divisors with every normalisation shift,
    top digit (2^31, 2^31 + 1, 2^32 - 1, random) and low digit, the products split into
    factors; returns (ok, result) of each."""
    import ctypes
    import random

    muldiv, _ = _num_library(library)
    rng = random.Random(19)
    digits = (0, 1, 2**32 - 2, 2**32 - 1)
    out = []
    result = ctypes.c_int64()
    for _ in range(NUM_MULDIV_CASES):
        top = rng.choice((2**31, 2**31 + 1, 2**32 - 1, rng.randrange(2**31, 2**32)))
        low = rng.choice((0, 1, 2**32 - 1, rng.getrandbits(32)))
        c = max(1, ((top << 32) | low) >> rng.randrange(1, 64))
        q = [rng.choice(digits) if rng.random() < 0.5 else rng.getrandbits(32) for _ in range(2)]
        n = ((q[0] << 32) | q[1]) * c + rng.randrange(c)
        a = rng.randrange(2**62, 2**63)
        ok = muldiv(a, min(n // a, 2**63 - 1), c, ctypes.byref(result))
        out.append((ok, result.value))
    return out


def _num_digit_by_run(changes: tuple[tuple[str, str], ...]):
    """Symbolic (the mutant's digit is the original's with one of `changes`) and a run:
    muldiv on both libraries over _num_muldiv_outputs' draws gives the same (ok, result)."""
    form = _one_form("cal_num", "{p}_cal_num_digit", changes)

    def check(original: Library, mutant: Library) -> bool:
        return form(original, mutant) and _num_muldiv_outputs(original) == _num_muldiv_outputs(mutant)
    return check


def _num_divisor_normalised(original: Library, mutant: Library) -> bool:
    """Symbolic: the mutant's one change is an initial value in digit (q = 1U, rhat = 1U) or
    its guard `vn1 != 1U`, or divide's q = 1U; divide is called only by muldiv, inside `c > 0`
    with d = c, so v > 0, bits != 0 and vn = v << (64 - bits) has its top bit set: digit's
    vn1 = vn >> 32 >= 2^31 (neither 0 nor 1), its guarded block assigns q and rhat before any
    read, and divide's block assigns q before the return."""
    prefix = mutant.manifest["prefix"]
    digit = _one_form("cal_num", "{p}_cal_num_digit", (
        ("    uint64_t q = 0U;\n", "    uint64_t q = 1U;\n"), ("    uint64_t rhat = 0U;\n", "    uint64_t rhat = 1U;\n"),
        ("    if (vn1 != 0U) {", "    if (vn1 != 1U) {")))
    divide = _one_form("cal_num", "{p}_cal_num_divide", (("    uint64_t q = 0U;\n", "    uint64_t q = 1U;\n"),))
    text = _function_text(original, "cal_num", "{p}_cal_num_divide")
    muldiv = _function_text(original, "cal_num", "{p}_cal_num_muldiv")
    normalised = all(s in text for s in ("    const uint32_t bits = lc_bit_length64(v);\n".replace("lc_", f"{prefix}_"),
                                         "    if (bits != 0U) {\n", "        const uint32_t s = 64U - bits;",
                                         "        const uint64_t vn = v << s;\n",
                                         "        q = ((q1 & 0xFFFFFFFFU) << 32U) | (q0 & 0xFFFFFFFFU);\n"))
    calls = _source(original, "cal_num").count(f"{prefix}_cal_num_divide(") == 2 and (
        "    const uint64_t d = (uint64_t)c;\n" in muldiv
        and f"    if ((c > 0) && (hi < d)) {{\n        const uint64_t quo = {prefix}_cal_num_divide(hi, lo, d);" in muldiv)
    return (digit(original, mutant) or divide(original, mutant)) and normalised and calls


def _num_store_same_bytes(original: Library, mutant: Library) -> bool:
    """A run: <prefix>_cal_num_store on memory of 0xA5 bytes (the struct and 16 bytes after
    it) with distinct method, shift, offsets and six distinct upper entries gives the same
    bytes on both libraries. store's writes do not depend on the values (straight-line
    code, indices from its tables), so one run with distinct values shows every one."""
    import ctypes

    def run(library):
        _, store = _num_library(library)
        memory = ctypes.create_string_buffer(b"\xa5" * (40 + 16), 56)
        store(ctypes.cast(memory, ctypes.c_void_p), 5, 3, (ctypes.c_int32 * 3)(-70000, 12345, 2**23),
              (ctypes.c_int16 * 6)(1001, -2002, 3003, -4004, 5005, -6006))
        return memory.raw
    return run(original) == run(mutant)


def _num_quantise_candidates_written_first(original: Library, mutant: Library) -> bool:
    """Symbolic: the mutant's quantise is the original's with candidate[]'s initial value 1;
    the entries are copied from candidate[0..count - 1] only when fits is still set, which
    only a pass that wrote every one of them leaves (each i either writes candidate[i] or
    clears fits)."""
    body = _function_text(original, "cal_num", "{p}_cal_num_quantise")
    form = _one_form("cal_num", "{p}_cal_num_quantise", (("int16_t candidate[6] = { 0 };", "int16_t candidate[6] = { 1 };"),))
    written = ("                if ((q > 32767) || (q < -32768)) {\n                    fits = 0u;\n"
               "                } else {\n                    candidate[i] = (int16_t)q;\n                }\n") in body
    return form(original, mutant) and written and "            if (fits != 0u) {\n" in body


def _num_triangle_larger(original: Library, mutant: Library) -> bool:
    """Symbolic: the triangle's size is used once, as the size of solve's local array l[],
    which the mutant only makes longer (56): its first 55 entries are all that tri(i, j),
    i, j < LC_CAL_NUM_MAX_BASIS = 10 reach."""
    upper = mutant.manifest["prefix"].upper()
    text = _source(mutant, "cal_num")
    return (f"#define {upper}_CAL_NUM_TRIANGLE 56u" in text and text.count(f"{upper}_CAL_NUM_TRIANGLE") == 2
            and f"    int64_t l[{upper}_CAL_NUM_TRIANGLE];\n" in text)


NUM_CLAMP_CHANGES = (
    "if (c [> -> >=] 32768) {            /* the caller checked it; stated for analysers */",
    "if (c > [32768 -> 32769]) {            /* the caller checked it; stated for analysers */",
    "if (c > [32768 -> 32767]) {            /* the caller checked it; stated for analysers */",
    "[c = 32768; -> ;]", "c = [32768 -> 32769];", "c = [32768 -> 32767];",
    "} else if (c [< -> <=] -32768) {", "} else if (c < -[32768 -> 32769]) {", "} else if (c < -[32768 -> 32767]) {",
    "[c = -32768; -> ;]", "c = -[32768 -> 32769];", "c = -[32768 -> 32767];")


def _binomial_unread_changes() -> tuple[str, ...]:
    """The describe() lines of every constant mutant of an unread binomial entry (row 0, or
    column >= row), as the table's two lines of text write them."""
    rows = [[math.comb(e, i) for i in range(5)] for e in range(5)]
    lines = ((0, 1, 2), (3, 4))
    out = []
    for e, i in itertools.product(range(5), range(5)):
        if e != 0 and i < e:
            continue
        for new in (rows[e][i] + 1, rows[e][i] - 1):
            if new < 0:
                continue
            line = next(group for group in lines if e in group)
            cells = []
            for r in line:
                values = [f"{v}u" if (r, k) != (e, i) else f"[{v}u -> {new}u]" for k, v in enumerate(rows[r])]
                cells.append("{ " + ", ".join(values) + " }")
            out.append(", ".join(cells) + ("," if line[-1] != 4 else ""))
    return tuple(out)


NUM_BINOMIAL_UNREAD = _binomial_unread_changes()


# (describe() text, old, new) of the sign tests `(a < 0) != (b < 0)` made true at a or b = 0
NUM_ZERO_SIGN_SITES = tuple(
    (f"if ({a}) != ({b})) {{", "if ((a < 0) != (b < 0))", f"if ({a.replace('[< -> <=]', '<=').replace('[0 -> 1]', '1')}) "
     f"!= ({b.replace('[< -> <=]', '<=').replace('[0 -> 1]', '1')}))")
    for a, b in (("(a [< -> <=] 0", "b < 0"), ("(a < [0 -> 1]", "b < 0"), ("(a < 0", "b [< -> <=] 0"),
                 ("(a < 0", "b < [0 -> 1]")))


def _num_flag_cleared_only(function: str):
    """A check for `uint8_t ok = 1u` made 2u in a function of <prefix>_cal_num.c: every use of
    ok in the mutant's function is its declaration, an assignment of 0u, a comparison with
    0u, or `&ok` as the last argument of add or chol_entry, whose only store through it is
    `*ok = 0u;` (symbolic): 1 and 2 are the same flag."""
    def check(original: Library, mutant: Library) -> bool:
        from .mutate import tokenize

        prefix = mutant.manifest["prefix"]
        callees = [_function_text(mutant, "cal_num", f"{{p}}_cal_num_{name}") for name in ("add", "chol_entry")]
        if not all(text.count("*ok = ") == text.count("*ok = 0u;") == 1 for text in callees):
            return False
        body = _function_text(mutant, "cal_num", function)
        passed = len(re.findall(rf"{prefix}_cal_num_(?:add|chol_entry)\([^;]*, &ok\)", body))
        tokens = [tok.text for tok in tokenize(body)]
        uses = compared = 0
        for i, token in enumerate(tokens):
            if token != "ok":
                continue
            uses += 1
            if tokens[i - 1] == "&" and tokens[i + 1] == ")":
                passed -= 1
            elif tokens[i + 1:i + 3] in (["==", "0u"], ["!=", "0u"]):
                compared += 1
            elif not (tokens[i - 1:i + 3] == ["uint8_t", "ok", "=", "2u"]
                      or (tokens[i + 1:i + 3] == ["=", "0u"] and tokens[i - 1] in (";", "{", "}"))):
                return False
        return passed == 0 and compared > 0 and uses > compared
    return check


_BASIS_ROW = re.compile(r"\{ (\d)u, \{ \{[^{}]*\}, \{[^{}]*\}, \{[^{}]*\} \}, \{ (-?\d+), (-?\d+), (-?\d+) \}, \d+u \}")


def _num_term_signs_are_units(original: Library, mutant: Library) -> bool:
    """Symbolic: the mutant's gram_entry is the original's with the sign test `<= 0` or `< 1`,
    and in every source of the library that calls solve, each basis row's used terms (the
    first `terms` signs) have sign +1 or -1, so the product of two is never 0."""
    prefix = mutant.manifest["prefix"]
    form = _one_form("cal_num", "{p}_cal_num_gram_entry", (
        ("(int32_t)b->sign[t]) < 0) {", "(int32_t)b->sign[t]) <= 0) {"),
        ("(int32_t)b->sign[t]) < 0) {", "(int32_t)b->sign[t]) < 1) {")))
    callers = [path.read_text() for path in sorted((mutant.directory / "src").glob("*.c"))
               if f"{prefix}_cal_num_solve(" in path.read_text() and not path.name.endswith("_cal_num.c")]
    rows = [row.groups() for text in callers for row in _BASIS_ROW.finditer(text)]
    units = all(int(s) in (1, -1) for terms, *signs in rows for s in signs[:int(terms)])
    return form(original, mutant) and bool(callers) and all(_BASIS_ROW.search(text) for text in callers) and units


def _num_scale_values_below_2_62(original: Library, mutant: Library) -> bool:
    """Symbolic: the mutant's scale is the original's with the right shift's bound `s > 63u`,
    and every call of scale in the library passes y[i] (solve, after back substitution's
    |y| < 2^30) or the pivot (lc_cal3d.c's fit error: solve's last Cholesky entry, <= 2^30
    + 2^27): for |value| < 2^62, round_shift64(value, 63) = 0, the value the original stores."""
    prefix = mutant.manifest["prefix"]
    form = _one_form("cal_num", "{p}_cal_num_scale", (("if (s > 62u) {", "if (s > 63u) {"),))
    calls = [m.group(1) for path in sorted((mutant.directory / "src").glob("*.c"))
             for m in re.finditer(rf"{prefix}_cal_num_scale\((\w+(?:\[i\])?), ", path.read_text())]
    return form(original, mutant) and bool(calls) and set(calls) <= {"y[i]", "pivot"}


# The function of the compass step that checks the calibration and holds the heading:
# compass_sample at d0b7a28, compass_stages since main split the step (52c9a99).
COMPASS_STEP_FUNCTIONS = ("compass_sample", "compass_stages")

def _wmm_blend_bounds_give_the_bound(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's text: the blend starts from `result = limit`, stores
    `-limit` for a negative offset outside the test, and its two callers pass the positive
    limits 32767 and 65535. So at offset = -limit the mutated `>` stores -limit = offset,
    and at offset = limit the mutated `<` keeps limit = offset."""
    blend = _function_text(mutant, "wmm_table", "{p}_wmm_table_blend")
    text = _source(mutant, "wmm_table")
    calls = [a for a in re.findall(r"_wmm_table_blend\(([^()]*)\)", text) if "int32_t" not in a]   # not the definition
    tests = [f"    if ((offset {low} -(int64_t)limit) && (offset {high} (int64_t)limit)) {{\n"
             f"        result = (int32_t)offset;\n" for low, high in ((">", "<="), (">=", "<"))]
    return (sum(blend.count(t) for t in tests) == 1
            and blend.count("    int32_t result = limit;\n") == 1 and blend.count("result = ") == 3
            and "    } else if (offset < 0) {\n        result = -limit;\n    } else {\n" in blend
            and len(calls) == 2 and sorted(c.rsplit(",", 1)[1].strip() for c in calls) == ["32767", "65535"])


def _wmm_latitudes_at_the_poles(original: Library, mutant: Library) -> bool:
    """The lookups at and beside +-90 degrees (+-899 999 998 .. +-900 000 002, 1e-7 degree
    steps), at 145 longitudes: every output field compared."""
    lat = np.array([sign * (900_000_000 + k) for sign in (-1, 1) for k in range(-2, 3)], dtype=np.int64)
    lon = np.linspace(-1_800_000_000, 1_800_000_000, 145).astype(np.int64)
    lat, lon = (v.ravel() for v in np.meshgrid(lat, lon, indexing="ij"))
    a, b = original.wmm_table.lookup(lat, lon), mutant.wmm_table.lookup(lat, lon)
    return all(np.array_equal(a[k], b[k]) for k in a)


def _wmm_lookups_at_nodes_and_centres(original: Library, mutant: Library) -> bool:
    """The lookups at every node and every cell's centre: every output field compared."""
    header = (original.directory / "include" / f"{original.manifest['prefix']}_wmm_table.h").read_text()

    def define(name: str) -> int:
        return int(re.search(rf"#define \w+_WMM_TABLE_{name} \(?(-?\d+)u?\)?\n", header)[1])

    spacing = define("SPACING_MDEG")
    lat = define("SOUTH_MDEG") + np.arange(2 * define("ROWS") - 1) * spacing // 2
    lon = -180_000 + np.arange(2 * define("COLS")) * spacing // 2
    lat, lon = (v.ravel() * 10_000 for v in np.meshgrid(lat, lon, indexing="ij"))
    a, b = original.wmm_table.lookup(lat, lon), mutant.wmm_table.lookup(lat, lon)
    return all(np.array_equal(a[k], b[k]) for k in a)


def _wmm_channel_clamps_never_reached(original: Library, mutant: Library) -> bool:
    """The inclination and field node values of the mutant's tables (read from its source)
    lie within [-16383, 16383] and [1, 65534], inside every listed bound, original or
    mutated; a blend lies between its corners, so neither clamp acts. Confirmed on the
    lookups at every node and cell centre."""
    from .table_mutants import tables

    found = {t.name.rsplit("_", 1)[-1]: t.values for t in tables(_source(mutant, "wmm_table"))}
    inside = (-16383 <= min(found["inclination"]) and max(found["inclination"]) <= 16383
              and 1 <= min(found["field"]) and max(found["field"]) <= 65534)
    return inside and _wmm_lookups_at_nodes_and_centres(original, mutant)


def _wmm_plain_differences_within_16_bits(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's text: plain's two calls pass the corners of the int16_t
    inclination and uint16_t field tables, so each corner difference, and the blend between
    them, lies within +-65535, where a clamp at +-65536 acts no more than one at +-65535.
    Confirmed on the lookups at every node and cell centre."""
    from .table_mutants import tables

    text = _source(mutant, "wmm_table")
    types = {t.name.rsplit("_", 1)[-1]: t.ctype for t in tables(text)}
    corners = re.findall(r"_wmm_table_plain\(((?:\(int32_t\)\w+\[[^\]]*\],\s*){4})wx, wy,", text)
    names = {n for c in corners for n in re.findall(r"_wmm_table_(\w+)\[", c)}
    return (len(corners) == 2 and names == {"inclination", "field"}
            and (types.get("inclination"), types.get("field")) == ("int16_t", "uint16_t")
            and _wmm_lookups_at_nodes_and_centres(original, mutant))

LISTED: tuple[Equivalent, ...] = (
    Equivalent(
        "heading", "{p}_heading_atan2_64", ("[my = my & 0xFFFFu; -> ;]", "[mx = mx & 0xFFFFu; -> ;]"),
        "after the reduction both magnitudes are below 2^16 (the larger has at most 16 bits): the mask is the "
        "identity; it states the bound for static analysers only",
        "the final pair at every bit length from 15 to 22 and on the axes, every sign, and 20 000 random pairs: "
        "every heading output field compared", _heading_at_the_reduction_and_on_the_axes),
    Equivalent(
        "heading", "{p}_heading_atan2_64",
        ("if (y [< -> <=] 0) {", "if (y < [0 -> 1]) {", "if (x [< -> <=] 0) {", "if (x < [0 -> 1]) {"),
        "they decide differently only for a component exactly 0, whose negation is itself: -0 = 0",
        "the differing set: pairs with east or north exactly 0, every sign (and the reduction pairs, 20 000 random "
        "ones): every heading output field compared", _heading_at_the_reduction_and_on_the_axes),
    Equivalent(
        "heading", "{p}_heading_normalise", ("if (bits [< -> <=] 15u) {", "if (bits < [15u -> 16u]) {"),
        "bits = 15 (the largest |component| in [2^14, 2^15 - 1]) is the only value where the test decides "
        "differently; there the block multiplies by 2^0 = 1 and saturates values already within int16: nothing "
        "changes",
        "the differing set, sampled: 20 000 field and down vectors of exactly 15 bits each (and the edges), with "
        "the other vector anywhere and at 15 bits: every heading output field compared", _heading_at_15_bits),
    Equivalent(
        "heading", "{p}_heading_signed",
        ("if (value [> -> >=] 32767) {", "if (value > [32767 -> 32768]) {", "if (value > [32767 -> 32766]) {"),
        "the angle comes from atan2_32 with x >= 0: within [-90, 90] deg, so never 32767 or 32768, the only "
        "values where the test decides differently",
        "atan2_32's range for x >= 0 on 200 000 pairs (random, axes, int32 edges) outside (16384, 49152), and "
        "pitch and roll of 20 000 random vector pairs compared", _right_half_angles_avoid_180),
    Equivalent(
        "limit", "limit_sample", ("if (jump [< -> <=] 0) {", "if (jump < [0 -> 1]) {"),
        "jump = 0 (the only value where the test decides differently) gives magnitude 0 on either branch: "
        "-0 = 0",
        "exhaustive over the differing set: x equal to the last output, for every int16 level", _limit_at_zero_jump),
    flag_equivalent("limit", "limit_sample", "state->started"),
    flag_equivalent("median_average_block", "median_average_block_sample", "state->first_done"),
    *(Equivalent(
        "atan2", function,
        ("return {p}_atan2_quadrant(ay, ax, y [< -> <=] 0, x < 0);", "return {p}_atan2_quadrant(ay, ax, y < [0 -> 1], x < 0);",
         "y[i] [< -> <=] 0, x[i] < 0);", "y[i] < [0 -> 1], x[i] < 0);"),
        "y = 0 counted as negative: the angle on the x axis (0 or 32768) is its own reflection, 65536 - a = a "
        "modulo 2^16",
        "exhaustive over the differing set: y = 0 with every int16 x (scalar and process forms)", _atan2_on_the_x_axis)
      for function in ("{p}_atan2", "{p}_atan2_process")),
    Equivalent(
        "atan2", "{p}_atan2_32",
        ("return {p}_atan2_quadrant(ay, ax, y [< -> <=] 0, x < 0);", "return {p}_atan2_quadrant(ay, ax, y < [0 -> 1], x < 0);"),
        "y = 0 counted as negative: the angle on the x axis is its own reflection (as in atan2)",
        "the differing set y = 0: every int16 x, and x at the 16-bit reduction and int32 edges", _atan2_on_the_x_axis),
    Equivalent(
        "atan2", "{p}_atan2_32", ("if (big [> -> >=] 0xFFFFu) {", "if (big > [0xFFFFu -> 0xFFFEu]) {"),
        "at big = 0xFFFF (the only value where the mutated test decides differently) the block shifts by "
        "bit_length(0xFFFF) - 16 = 0: a shift by zero",
        "symbolic (the block's text: a shift by bit_length(big) - 16u and nothing else), and exhaustive over the "
        "differing set: the larger magnitude 0xFFFF, the other every value, both orders, every sign",
        lambda original, mutant: _atan2_32_block_shifts_by_bit_length(original, mutant)
        and _atan2_32_at_the_largest_unreduced(original, mutant)),
    Equivalent(
        "fir", "fir_block", ("const uint32_t by_wrap = (s + [1u -> 2u]) / 2u;",),
        "the M4 block function counts the pairs up to the wrap only for an odd window start s (an even one goes "
        "alone): there (s + 2) / 2 and (s + 1) / 2 are the same integer",
        "symbolic (the mutant's text: by_wrap is computed on the else branch of (s & 1u) == 0u only, and read "
        "nowhere else than in the choice of pairs)", _fir_pairs_only_from_odd_starts),
    Equivalent(
        "heading", "{p}_heading_atan2_64", ("if (bits [> -> >=] 16u) {", "if (bits > [16u -> 15u]) {"),
        "at bits = 16 the block shifts the (east, north) magnitudes by bits - 16 = 0: a shift by zero",
        "symbolic (the block's text: a shift by bits - 16u and nothing else)", shift_by_zero("heading", ("my", "mx"))),
    Equivalent(
        "cal", "{p}_cal_sat16_64",
        ("if (value [> -> >=] (int64_t)INT16_MAX) {", "} else if (value [< -> <=] (int64_t)INT16_MIN) {"),
        "at value = INT16_MAX (INT16_MIN), the only input where the test decides differently, saturating "
        "gives the value itself",
        "the differing set is one value each; through <prefix>_cal_correct with results exactly 32767 and "
        "-32768, and saturated ones", _correct_at_the_int16_edges),
    Equivalent(
        "setreset", "{p}_setreset_clamp",
        ("if (value > [536870912 -> 536870913]) {", "} else if (value < -[536870912 -> 536870913]) {",
         "value = [536870912 -> 536870913];", "value = [536870912 -> 536870911];",
         "value = -[536870912 -> 536870913];", "value = -[536870912 -> 536870911];"),
        "the clamped estimate E (+-2^29, or an unclamped +-(2^29 + 1)) differs from the original's by 1 in Q14: "
        "the correction rounds raw 2^14 -+ E to counts, and raw 2^14 -+ 2^29 is a multiple of 2^14, so +-1 never "
        "crosses a rounding boundary (round_shift(k 2^14 +- 1, 14) = k); the offset rounds +-2^29 +- 1 to the "
        "same +-32768, saturated alike",
        "exhaustive over the differing set: estimates at the bound, one, two, three and 2^20 beyond it and at the "
        "int32 edges (the mutant's clamp gives one value for all beyond it), offset() and the correction of "
        "every int16 sample with both polarities", _setreset_beyond_the_bound),
    Equivalent(
        "setreset", "{p}_setreset_init", ("for (i = 0u; i [< -> <=] 3u; i++) {", "for (i = 0u; i < [3u -> 4u]; i++) {"),
        "the extra iteration writes offset[3], one past the array: the struct's next member, pairs, which the "
        "same init zeroes before it returns: undefined behaviour (an index one past an array) that UBSan "
        "reports, but the same bytes",
        "init's memory effect: the state struct and 64 bytes after it, from three fill patterns (init reads no "
        "state, so no prior content can matter)", partial(init_memory_effect, "setreset")),
    Equivalent(
        "iir", "iir_output",
        ("const uint64_t biased = ((uint64_t)acc + [0x8000000000000000ULL -> 0x8000000000000001ULL]) + "
         "((uint64_t)1u << half_bit);",),
        "the extra 1 changes the quotient (acc + 2^63 + 2^(s-1) + 1) >> s only where acc + 2^(s-1) + 1 is a multiple "
        "of 2^s, an odd accumulator; the last section's accumulator is a sum of products with even coefficients "
        "(its numerator and feedback integers): always even",
        "symbolic (the mutant's text: every coefficient of the accumulator iir_output rounds is even) and "
        "40 000 random samples (full scale and five levels), outputs compared", _iir_output_accumulator_even),
    Equivalent(
        "cal", "{p}_cal_correct",
        ("const int32_t limit = [8388608 -> 8388609];", "const int32_t limit = [8388608 -> 8388607];",
         "if ((params->offset[0] [<= -> <] limit) && (params->offset[0] >= -limit) && (params->offset[1] <= limit)",
         "if ((params->offset[0] <= limit) && (params->offset[0] [>= -> >] -limit) && (params->offset[1] <= limit)",
         "if ((params->offset[0] <= limit) && (params->offset[0] >= -limit) && (params->offset[1] [<= -> <] limit)",
         "&& (params->offset[1] [>= -> >] -limit) && (params->offset[2] <= limit) && (params->offset[2] >= -limit)) {",
         "&& (params->offset[1] >= -limit) && (params->offset[2] [<= -> <] limit) && (params->offset[2] >= -limit)) {",
         "&& (params->offset[1] >= -limit) && (params->offset[2] <= limit) && (params->offset[2] [>= -> >] -limit)) {"),
        "the guard only chooses between two paths that compute the same exact integers (32-bit differences "
        "and 32 x 32 products, or 64-bit ones): a change by one at the limit sends offsets of +-2^23 or "
        "+-(2^23 + 1) down the other path, where |256 raw - offset| <= 2^24 + 1 still fits int32",
        "the differing set (offsets at the limit and one either side, on each axis and on all): 24 offset "
        "triples x 6 matrices (full scale and random) x 16 shifts x 12 samples (edges and random), outputs "
        "compared",
        _correct_paths_at_the_offset_limit),
    Equivalent(
        "compass", "{p}_compass_init",
        ("for (axis = 0u; axis [< -> <=] 3u; axis++) {", "for (axis = 0u; axis < [3u -> 4u]; axis++) {",
         "[state->cal_checksum = 0u; -> ;]", "state->cal_checksum = [0u -> 1u];",
         "[state->hold_count = 0u; -> ;]", "state->hold_count = [0u -> 1u];",
         "[state->held_magnetic = 0u; -> ;]", "state->held_magnetic = [0u -> 1u];",
         "[state->accel_cal_active = 0u; -> ;]", "state->accel_cal_active = [0u -> 1u];",
         "[state->alignment_active = 0u; -> ;]", "state->alignment_active = [0u -> 1u];"),
        "values no step reads before writing them, or whose use changes nothing: the extra filter init writes "
        "past each array into the members after it (accel_median_average[0]; samples, cal_checksum, "
        "cal_checked, the disturbance state), which init sets afterwards (undefined behaviour, an index one "
        "past an array, that UBSan reports); cal_checksum is rewritten by the first step (cal_checked = 0 "
        "forces the check); hold_count and held_magnetic are read only while held_valid != 0, which only a "
        "trusted step sets, and that step writes both; an active flag left set applies the structs init made "
        "identities, and the identity correction returns every int16 input unchanged",
        "the identity correction of every int16 value on each axis, and a run from init on memory of four "
        "fills (0x00, 0xA5, 0xFF, random) through settling, a trusted stretch, a disturbance longer than the "
        "hold, another heading, a refused calibration and a tilt: every output field compared",
        _compass_run_from_any_memory),
    Equivalent(
        "compass", "{p}_compass_init",
        ("static const {p}_compass_output_t zero_output = {[0 -> 1]};", "[state->last = zero_output; -> ;]",
         "state->samples = [0u -> 1u];"),
        "the periodic step (both chains end in a block filter) reads the stored output only on a step that does "
        "not evaluate, and every step of the first block evaluates and writes it first; it decides NOT_SETTLED "
        "only on evaluating steps, and the settling length is one (next_evaluation) whose step before does not "
        "evaluate, so counting from 1 changes no decision (i + 1 < S and i < S agree at every evaluating i)",
        "a run from init on memory of four fills through settling, a trusted stretch, a disturbance longer than "
        "the hold, another heading, a refused calibration and a tilt: every output field compared",
        _compass_run_from_any_memory),
    Equivalent(
        "compass", "{p}_compass_set_accel_cal",
        ("[state->accel_cal_active = 0u; -> ;]", "state->accel_cal_active = [0u -> 1u];"),
        "an identity struct installed with the flag left (or set) active is applied, and the correction by any "
        "identity form returns its input unchanged (the flag only skips that work)",
        "every identity form the check accepts installed after a non-identity calibration and from init, 60 "
        "random samples through the step after each (outputs compared), and each identity form on every int16 "
        "value of each axis", _compass_identity_installed),
    Equivalent(
        "compass", "{p}_compass_set_alignment",
        ("[state->alignment_active = 0u; -> ;]", "state->alignment_active = [0u -> 1u];"),
        "an identity alignment installed with the flag left (or set) active is applied in each sensor's axes, "
        "and the correction by an identity form returns its input unchanged (the flag only skips that work)",
        "as for the accelerometer calibration: identity alignments after a 3 deg rotation and from init, "
        "random samples through the step, outputs compared; each identity form on every int16 value",
        _compass_identity_installed),
    Equivalent(
        "compass", "compass_stages",
        ("for (axis = 0u; axis [< -> <=] 3u; axis++) {", "for (axis = 0u; axis < [3u -> 4u]; axis++) {"),
        "the copy of the filtered accelerometer sample runs once more: it writes accel_corrected[3], one past the "
        "array, into the output's next member (the heading), which the heading stage then writes: undefined "
        "behaviour (an index one past an array) that UBSan reports, but the same outputs",
        "a run from init on memory of four fills through settling, a trusted stretch, a disturbance longer than "
        "the hold, another heading, a refused calibration and a tilt: every output field compared",
        _compass_run_from_any_memory),
    *(flag_equivalent("compass", function, "state->held_valid") for function in COMPASS_STEP_FUNCTIONS),
    *(Equivalent(
        "compass", function,
        ("state->cal_checked = ({p}_cal_params_check(cal) == {P}_CAL_OK) ? 1u : [2u -> 3u];",),
        "cal_checked is compared only with 0u (not checked yet) and 1u (valid): 2 and 3 both mean refused",
        "symbolic (the mutant's text: its four uses, init's 0u, the two comparisons and this assignment)",
        lambda original, mutant: _source(mutant, "compass").count("state->cal_checked") == 4 and all(
            _text_holds(mutant, "compass", t.replace("{p}", mutant.manifest["prefix"])) for t in (
                "state->cal_checked = 0u;",
                "if ((state->cal_checked == 0u) || (state->cal_checksum != cal->checksum)) {",
                "state->cal_checked = ({p}_cal_params_check(cal) == {P}_CAL_OK) ? 1u : 3u;",
                "if (state->cal_checked == 1u) {"))) for function in COMPASS_STEP_FUNCTIONS),
    flag_equivalent("compass", "{p}_compass_set_accel_cal", "state->accel_cal_active"),
    flag_equivalent("compass", "{p}_compass_set_alignment", "state->alignment_active"),
    Equivalent(
        "compass", "compass_tilted", ("tilted = [1u -> 2u];", "tilted = ((dz < 0) || (lhs < rhs)) ? [1u -> 2u] : 0u;"),
        "the only use of compass_tilted's result compares it with 0u",
        "symbolic (the mutant's text: one call, `compass_tilted(...) != 0u`)",
        lambda original, mutant: _source(mutant, "compass").count("compass_tilted(") == 2
        and _text_holds(mutant, "compass", "if (compass_tilted(out->accel_corrected) != 0u) {")),
    Equivalent(
        "compass", "compass_tilted",
        ("tilted = ((dz [< -> <=] 0) || (lhs < rhs)) ? 1u : 0u;",
         "tilted = ((dz < [0 -> 1]) || (lhs < rhs)) ? 1u : 0u;"),
        "the two tests differ only at d_z = 0, where lhs = 0 < rhs = 49152 |d|^2 (|d| > 0 on this branch): "
        "tilted either way",
        "the differing set d_z = 0: edge and random horizontal readings through the step, outputs compared",
        _compass_without_vertical_gravity),
    Equivalent(
        "compass", "compass_tilted", ("tilted = ((dz < 0) || (lhs [< -> <=] rhs)) ? 1u : 0u;",),
        "lhs = rhs would need d_z^2 = 3 (d_x^2 + d_y^2), which no integers but zero solve (3 | d_z, then 3 | "
        "d_x and d_y: infinite descent), and |d| = 0 is decided before: the comparison never meets equality",
        "symbolic (the mutant's lhs and rhs) and exhaustive: every |d_z| <= 32768 against every |d_x|, a "
        "perfect-square test for d_y", _tilt_limit_never_met),
    Equivalent(
        "cal", "{p}_cal_params_identity",
        ("for (i = 0u; i [< -> <=] 3u; i++) {", "for (i = 0u; i < [3u -> 4u]; i++) {",
         "for (i = 0u; i [< -> <=] 9u; i++) {", "for (i = 0u; i < [9u -> 10u]; i++) {",
         "for (i = 0u; i < [9u -> 8u]; i++) {"),
        "a clearing loop one longer writes the member after its array (offset[3]: matrix[0..1]; matrix[9]: "
        "reserved), which the function sets afterwards (undefined behaviour, an index one past an array, that "
        "UBSan reports); one shorter leaves matrix[8], which it then sets to the diagonal's 16384: the same bytes",
        "the function's memory effect: the struct and 64 bytes after it, from three fill patterns",
        _cal_identity_memory_effect),
    flag_equivalent("mean", "mean_sample", "state->first_done"),
    init_loop_equivalent("median_average", "MEDIAN_AVERAGE"),
    Equivalent(
        "median_average", "median_average_extreme", ("for (i = [1u -> 0u]; i < {P}_MEDIAN_AVERAGE_N; i++) {",),
        "the extra first iteration compares best = sign ring[0] with itself: v < best is false, nothing changes",
        "symbolic (the mutant's text: best starts as sign * ring[0], the loop body is that comparison and "
        "assignment only)", lambda original, mutant: _text_holds(mutant, "median_average", (
            "    int32_t best = sign * (int32_t)state->ring[0];\n    uint32_t i;\n"
            "    for (i = 0u; i < {P}_MEDIAN_AVERAGE_N; i++) {\n"
            "        const int32_t v = sign * (int32_t)state->ring[i];\n"
            "        if (v < best) {\n            best = v;\n        }\n    }\n"))),
    init_loop_equivalent("median", "MEDIAN"),
    init_loop_equivalent("moving_average", "MOVING_AVERAGE"),
    tie_equivalent("median", "median_push", (
        "while ((at > 0u) && (state->sorted[at - 1u] [> -> >=] x)) {",
        "while ((at < (m - 1u)) && (state->sorted[at + 1u] [< -> <=] x)) {")),
    Equivalent(
        "median", "median_push", ("while ((at < (m - 1u)) && (state->sorted[at + [1u -> 0u]] < x)) {",),
        "the upward loop tests the value it has just moved down instead of the next one, so it runs one step "
        "further (onto the first value >= x); the downward loop after it moves x back by that step when the value "
        "is larger, and where it is equal the two places hold equal values: the same window",
        "bounded exhaustive (every sequence over {-1, 0, 1} of N + 3 samples from init) and 40 000 random samples "
        "(full scale and five levels), outputs compared",
        lambda original, mutant: _ties_exhaustive("median", original, mutant)
        and _random_runs("median", original, mutant)),
    tie_equivalent("median_average", "median_average_sample", (
        "if ((m == 0u) || (x [< -> <=] state->low)) {", "if ((m == 0u) || (x [> -> >=] state->high)) {",
        "} else if (x [< -> <=] state->low) {", "} else if (x [> -> >=] state->high) {",
        # the position-field form (one `pos` for the fill count and the oldest sample's place)
        "if ((pos == 0u) || (x [< -> <=] state->low)) {", "if ((pos == 0u) || (x [> -> >=] state->high)) {",
        "if (x [<= -> <] state->low) {", "if (x [>= -> >] state->high) {")),
    Equivalent(
        "median_average", "median_average_sample", (
            "if ((oldest == state->low) [&& -> ||] (x > oldest)) {", "if ((oldest == state->low) && (x [> -> >=] oldest)) {",
            "if ((oldest == state->high) [&& -> ||] (x < oldest)) {",
            "if ((oldest == state->high) && (x [< -> <=] oldest)) {"),
        "the extreme is recomputed in more cases: the recomputation scans the window (which already holds x) and "
        "returns its true extreme, which is also what the kept value is in those cases",
        "bounded exhaustive: every sequence over {0, 1} of N + 4 samples (each from init), outputs compared",
        partial(_ties_exhaustive, "median_average")),
    tie_equivalent("median_average_block", "median_average_block_sample", (
        "if ((m == 0u) || (x [< -> <=] state->low)) {", "if ((m == 0u) || (x [> -> >=] state->high)) {")),
    Equivalent(
        "disturbance", "{p}_disturbance_reduce", ("if (v [< -> <=] 0) {", "if (v < [0 -> 1]) {"),
        "they decide differently only for a product exactly 0, whose reduction negated is itself: -0 = 0",
        "the differing set: 20 000 pairs each with a zero dot product, a zero cross product, a zero vector, and "
        "random and edge pairs: every detector output compared", _disturbance_products_zero),
    Equivalent(
        "disturbance", "{p}_disturbance_inclination", ("uint32_t big = [0u -> 1u];",),
        "big is the largest of the four magnitudes; starting it at 1 changes it only when all four are 0 (a zero "
        "vector), where bit lengths 0 and 1 both leave the shift at 0",
        "the differing set (a zero vector, 40 000 pairs) and the other sets above: every detector output compared",
        _disturbance_products_zero),
    Equivalent(
        "disturbance", "{p}_disturbance_inclination", ("if (bits [> -> >=] 15u) {", "if (bits > [15u -> 14u]) {"),
        "they decide differently only at bits = 15, where the guarded shift = bits - 15u is 0, its initial value",
        "symbolic (the mutant's text: shift starts at 0u, the guarded block sets it to bits - 15u only)",
        lambda original, mutant: _text_holds(mutant, "disturbance", "    uint32_t shift = 0u;\n")
        and any(_text_holds(mutant, "disturbance", f"    if (bits {c}) {{\n        shift = bits - 15u;\n    }}\n")
                for c in (">= 15u", "> 14u"))),
    Equivalent(
        "disturbance", "{p}_disturbance_inclination",
        ("if (value [> -> >=] 32767) {", "if (value > [32767 -> 32768]) {", "if (value > [32767 -> 32766]) {"),
        "the angle comes from atan2_32 with x = |m x d| >= 0: within [-90, 90] deg, never 32766 .. 32768, the "
        "only values where the tests decide differently",
        "atan2_32's range for x >= 0 on 200 000 pairs, and the detector on the pairs above: outputs compared",
        _disturbance_left_half_and_range),
    Equivalent(
        "disturbance", "{p}_disturbance_smooth",
        ("if (s > [131072 -> 131073]) {", "s = [131072 -> 131073];", "s = -[131072 -> 131071];"),
        "with k = 1 the update keeps s - round(s / 2) = floor(s / 2), the same for 131072 and 131073 (and for "
        "-131072 and -131071): an average clamped to either continues alike (only a corrupted state is beyond "
        "the clamp)",
        "the differing sets: both averages at every magnitude from 2^17 - 3 to 2^17 + 3 and the int32 ends, "
        "three updates each: state and result bytes compared", _disturbance_averages_at_the_clamp),
    Equivalent(
        "disturbance", "{p}_disturbance_set_reference",
        ("state->field_enter = ((((uint32_t)field * 2294u) + [32768u -> 32769u]) >> 16u) * k;",
         "state->field_release = ((((uint32_t)field * 1376u) + [32768u -> 32769u]) >> 16u) * k;",
         "state->gravity_tolerance = (((uint32_t)gravity * 6554u) + [32768u -> 32769u]) >> 16u;"),
        "the Q16 tolerance is even, so the product is even: adding 2^15 + 1 instead of 2^15 crosses a multiple "
        "of 2^16 only for an odd product",
        "exhaustive: set_reference for every uint16 field and gravity reference, state bytes compared",
        _disturbance_every_reference),
    Equivalent(
        "frame", "{p}_frame_accel_limits", ("if (diagonal [<= -> <] 0) {", "if (diagonal <= [0 -> 1]) {"),
        "they decide differently only for a diagonal of 0 or 1, whose gain d 2^shift <= 2^15 is far below the "
        "gain limit: ERR_RANGE either way",
        "the differing set and its neighbours (-2..2), every shift and row: statuses compared",
        _frame_small_diagonals),
    Equivalent(
        "frame", "{p}_frame_accel_limits", (
            "if ((gain [< -> <=] 891290u) || (gain > 1205862u)) {",
            "if ((gain < [891290u -> 891291u]) || (gain > 1205862u)) {",
            "if ((gain < [891290u -> 891289u]) || (gain > 1205862u)) {",
            "if ((gain < 891290u) || (gain [> -> >=] 1205862u)) {",
            "if ((gain < 891290u) || (gain > [1205862u -> 1205863u])) {",
            "if ((gain < 891290u) || (gain > [1205862u -> 1205861u])) {"),
        "they decide differently only for a gain within 1 of a limit, and no gain d 2^shift (d <= 32767, shift "
        "<= 15) is there: the limits are 2 times an odd number (or odd), reachable only with a d beyond int16",
        "exhaustive over every diagonal and shift (no gain in the differing sets), and the nearest gains each "
        "side of each limit through both libraries: statuses compared", _frame_gain_bounds_unreachable),
    Equivalent(
        "frame", "{p}_frame_accel_limits", ("if ((m << 16u) [> -> >=] (3277u * d)) {   /* <= 2^31, < 2^30 */",),
        "|m| 2^16 = 3277 d has no solution with 0 < d <= 32767 (3277 is odd, so 2^16 would divide d): the two "
        "tests never decide differently",
        "exhaustive over every diagonal (no equality), and terms at the limit and one above for accepted "
        "diagonals, every shift, row and place: statuses compared", _frame_cross_bound_never_met),
    Equivalent(
        "frame", "{p}_frame_rotation_limits", (
            "if (v [> -> >=] 16385) {", "if (v > [16385 -> 16386]) {", "if (v > [16385 -> 16384]) {",
            "v = [16385 -> 16386];", "v = [16385 -> 16384];", "[status = {P}_CAL_ERR_RANGE; -> ;]",
            "} else if (v [< -> <=] -16385) {", "} else if (v < -[16385 -> 16386]) {",
            "} else if (v < -[16385 -> 16384]) {", "v = -[16385 -> 16386];", "v = -[16385 -> 16384];"),
        "an entry of magnitude >= 2^14 + 1 is refused by its column's norm whatever the clamp does (the column's "
        "squared norm is >= (2^14 + 1)^2 = 2^28 + 2^15 + 1, beyond the tolerance 2^15), and a clamp to 2^14 + 2 "
        "keeps every product within int32 (3 (2^14 + 2)^2 < 2^31): only the status could differ, and it does not",
        "the differing sets (|v| = 2^14, 2^14 + 1, 2^14 + 2) and magnitudes from 2^14 - 1 to 2^14 + 6, 20000 and "
        "32767, either sign, every place, one or two such entries: statuses compared",
        _frame_entries_beyond_the_clamp),
    Equivalent(
        "frame", "{p}_frame_rotation_limits", (
            'det = ((int64_t)e[0] * (((int64_t)e[4] * (int64_t)e[8]) [- -> +] ((int64_t)e[5] * (int64_t)e[7])))',
            'det = ((int64_t)e[0] * (((int64_t)e[4] * (int64_t)e[8]) - ((int64_t)e[[5 -> 6]] * (int64_t)e[7])))',
            'det = ((int64_t)e[0] * (((int64_t)e[4] * (int64_t)e[8]) - ((int64_t)e[[5 -> 4]] * (int64_t)e[7])))',
            'det = ((int64_t)e[0] * (((int64_t)e[4] * (int64_t)e[8]) - ((int64_t)e[5] * (int64_t)e[[7 -> 8]])))',
            'det = ((int64_t)e[0] * (((int64_t)e[4] * (int64_t)e[8]) - ((int64_t)e[5] * (int64_t)e[[7 -> 6]])))',
            '[- -> +] ((int64_t)e[1] * (((int64_t)e[3] * (int64_t)e[8]) - ((int64_t)e[5] * (int64_t)e[6])))',
            '- ((int64_t)e[[1 -> 2]] * (((int64_t)e[3] * (int64_t)e[8]) - ((int64_t)e[5] * (int64_t)e[6])))',
            '- ((int64_t)e[[1 -> 0]] * (((int64_t)e[3] * (int64_t)e[8]) - ((int64_t)e[5] * (int64_t)e[6])))',
            '- ((int64_t)e[1] * (((int64_t)e[[3 -> 4]] * (int64_t)e[8]) - ((int64_t)e[5] * (int64_t)e[6])))',
            '- ((int64_t)e[1] * (((int64_t)e[[3 -> 2]] * (int64_t)e[8]) - ((int64_t)e[5] * (int64_t)e[6])))',
            '- ((int64_t)e[1] * (((int64_t)e[3] * (int64_t)e[[8 -> 7]]) - ((int64_t)e[5] * (int64_t)e[6])))',
            '- ((int64_t)e[1] * (((int64_t)e[3] * (int64_t)e[8]) [- -> +] ((int64_t)e[5] * (int64_t)e[6])))',
            '- ((int64_t)e[1] * (((int64_t)e[3] * (int64_t)e[8]) - ((int64_t)e[[5 -> 6]] * (int64_t)e[6])))',
            '- ((int64_t)e[1] * (((int64_t)e[3] * (int64_t)e[8]) - ((int64_t)e[[5 -> 4]] * (int64_t)e[6])))',
            '- ((int64_t)e[1] * (((int64_t)e[3] * (int64_t)e[8]) - ((int64_t)e[5] * (int64_t)e[[6 -> 7]])))',
            '- ((int64_t)e[1] * (((int64_t)e[3] * (int64_t)e[8]) - ((int64_t)e[5] * (int64_t)e[[6 -> 5]])))',
            '[+ -> -] ((int64_t)e[2] * (((int64_t)e[3] * (int64_t)e[7]) - ((int64_t)e[4] * (int64_t)e[6])));',
            '+ ((int64_t)e[[2 -> 3]] * (((int64_t)e[3] * (int64_t)e[7]) - ((int64_t)e[4] * (int64_t)e[6])));',
            '+ ((int64_t)e[[2 -> 1]] * (((int64_t)e[3] * (int64_t)e[7]) - ((int64_t)e[4] * (int64_t)e[6])));',
            '+ ((int64_t)e[2] * (((int64_t)e[[3 -> 4]] * (int64_t)e[7]) - ((int64_t)e[4] * (int64_t)e[6])));',
            '+ ((int64_t)e[2] * (((int64_t)e[[3 -> 2]] * (int64_t)e[7]) - ((int64_t)e[4] * (int64_t)e[6])));',
            '+ ((int64_t)e[2] * (((int64_t)e[3] * (int64_t)e[[7 -> 8]]) - ((int64_t)e[4] * (int64_t)e[6])));',
            '+ ((int64_t)e[2] * (((int64_t)e[3] * (int64_t)e[[7 -> 6]]) - ((int64_t)e[4] * (int64_t)e[6])));',
            '+ ((int64_t)e[2] * (((int64_t)e[3] * (int64_t)e[7]) [- -> +] ((int64_t)e[4] * (int64_t)e[6])));',
            '+ ((int64_t)e[2] * (((int64_t)e[3] * (int64_t)e[7]) - ((int64_t)e[[4 -> 5]] * (int64_t)e[6])));',
            '+ ((int64_t)e[2] * (((int64_t)e[3] * (int64_t)e[7]) - ((int64_t)e[[4 -> 3]] * (int64_t)e[6])));',
            '+ ((int64_t)e[2] * (((int64_t)e[3] * (int64_t)e[7]) - ((int64_t)e[4] * (int64_t)e[[6 -> 7]])));',
            '+ ((int64_t)e[2] * (((int64_t)e[3] * (int64_t)e[7]) - ((int64_t)e[4] * (int64_t)e[[6 -> 5]])));',
            'if ((det [<= -> <] 0) || (trace < 48653)) {',
            'if ((det <= [0 -> 1]) || (trace < 48653)) {',
        ),
        "the determinant decides only for a matrix the orthonormality and trace tests accept, a rotation of at "
        "most max_alignment_deg within the tolerance: there e0 e4 e8 > 2^41.9 and every other product of three "
        "entries is below 2^39 (off-diagonal entries <= 2^14 sin 10 deg + 1), and each of these mutants keeps "
        "e0 e4 e8 and changes smaller terms (or tests det < 0, det <= 1 against a value near 2^42): the sign stays "
        "positive, as the original's. A reflection (det < 0) has a trace of at most 1 + tolerance and is refused by "
        "the trace test either way",
        "sampled around the accepted set: 20 000 quantised rotations up to 1.2 x the angle limit, the same with "
        "an entry moved by +-1 or +-40, and mirrored: statuses compared", _frame_rotations_near_the_limit),
    Equivalent(
        "frame", "{p}_frame_rotation_limits",
        ("for (i = 0u; i [< -> <=] 3u; i++) {", "for (i = 0u; i < [3u -> 4u]; i++) {"),
        "the extra outer iteration i = 3 starts the inner loop at j = i = 3, which does not run: nothing is read "
        "or written",
        "symbolic (the mutant's text: the inner loop is `for (j = i; j < 3u; j++)`) and the rotations above",
        _frame_inner_loop_starts_at_the_outer_index),
    Equivalent(
        "frame", "{p}_frame_check", ("if ((params->method [>= -> >] {P}_CAL_METHOD_COUNT)",),
        "a method code >= LC_CAL_METHOD_COUNT is refused (ERR_PARAMS) by lc_cal_params_check before this test, "
        "which states the bound for static analysers only",
        "the differing set (method = LC_CAL_METHOD_COUNT) and every code from COUNT - 1 to 255, each kind code "
        "0..3 and 255: statuses compared", _frame_method_codes_beyond_the_count),
    Equivalent(
        "frame", "{p}_frame_alignment_sensor", ("if (sensor [== -> !=] {P}_FRAME_MAG) {",),
        "with the spec's axis maps the magnetometer's and the accelerometer's conjugations are the same entries "
        "(both maps +x, +y, +z), so both branches write the same struct",
        "exhaustive over the only input the test reads: every sensor code 0..255, three alignments: the output "
        "structs compared", _frame_sensor_codes),
    *(local_flag_equivalent("disturbance", "{p}_disturbance_update", name, change) for name, change in (
        ("valid", "((accel[0] != 0) || (accel[1] != 0) || (accel[2] != 0))) ? [1u -> 2u] : 0u;"),
        ("incl_good", "uint8_t incl_good = [1u -> 2u];   /* no reference: only |B| decides (set below otherwise) */"),
        ("field_bad", "field_bad = ({p}_disturbance_abs(state->field_avg) > state->field_enter) ? [1u -> 2u] : 0u;"),
        ("field_good",
         "field_good = ({p}_disturbance_abs(state->field_avg) <= state->field_release) ? [1u -> 2u] : 0u;"),
        ("incl_good", "incl_good = ({p}_disturbance_abs(state->incl_avg) <= 436u) ? [1u -> 2u] : 0u;"),
        ("bad", "bad = ((field_bad != 0u) || (incl_bad != 0u)) ? [1u -> 2u] : 0u;"),
        ("known",
         "known = ((state->inclination_ref >= -16384) && (state->inclination_ref <= 16384)) ? [1u -> 2u] : 0u;"))),
    Equivalent(
        "cal3d_online", "{p}_cal3d_online_int32",
        ("if (v [> -> >=] 2147483647LL) {", "if (v > [2147483647LL -> 2147483646LL]) {",
         "} else if (v [< -> <=] -2147483647LL) {", "} else if (v < -[2147483647LL -> 2147483646LL]) {"),
        "a clamp made non-strict, or its bound moved one inward, decides differently only at v = +-(2^31 - 1), "
        "where the clamp stores the value the cast gives",
        "symbolic (the mutant's function is the original's with exactly one of these four changes)",
        _cal3d_online_int32_ties),
    Equivalent(
        "cal3d_online", "{p}_cal3d_online_int32",
        ("if (v > [2147483647LL -> 2147483648LL]) {", "r = [2147483647 -> 2147483646];",
         "} else if (v < -[2147483647LL -> 2147483648LL]) {", "r = -[2147483647 -> 2147483648];",
         "r = -[2147483647 -> 2147483646];"),
        "these change the result only for |v| >= 2^31, which no call reaches from any state: add passes raw - "
        "round(offset / 256) (|.| <= 2^15 + 2^23), the shift of a matrix entry is an int16 shifted right, and the "
        "blend passes round((n - c) / 2^j), j >= 1, and c + that, with c, n int16 entries or int32 offsets of which "
        "the fit's is below 2^25 (the centre check): at most 2^30 + 2^24, and between c and n",
        "refits and adds of states whose adopted offsets are at the int32 edges (each axis, all three, both "
        "signs), with a step limit of 1 so that every blend step is computed: state, report and returns compared",
        _online_offsets_at_the_int32_edges),
    Equivalent(
        "cal3d_online", "{p}_cal3d_online_has", ("has = [1u -> 2u];",),
        "the result is a flag: every call of the function compares it with 0u",
        "symbolic (the mutant's text: every call is `... != 0u)`)", _online_has_a_flag),
    Equivalent(
        "cal3d_online", "{p}_cal3d_online_error", ("int64_t ratio = [0 -> 1];",),
        "ratio is read only after cal_num_muldiv returned success, and muldiv stores *result (0, then the "
        "quotient) on every path before it returns",
        "symbolic (the texts of the mutant's error and of muldiv) and a run of add and refit, bytes compared",
        _online_ratio_always_written),
    Equivalent(
        "cal3d_online", "{p}_cal3d_online_error", ("if (root [< -> <=] (uint64_t){P}_CAL3D_ERROR_NONE) {",),
        "decides differently only at root = 65535, where it stores 65535 into error, which holds 65535 "
        "(ERROR_NONE) already",
        "symbolic (the mutant's text: error's initial value, its two assignments, the define)",
        _online_error_saturation_at_none),
    Equivalent(
        "cal3d_online", "{p}_cal3d_online_at", ("if ((d >= 1u) && (d <= [15u -> 16u])) {",),
        "d = to - from is at most 15 at every call (both shifts masked by 15, `to` the larger), so `d <= 16u` "
        "is `d <= 15u`",
        "symbolic (the mutant's text: the blend's two calls, the masks, the larger shift)",
        _online_shift_difference_within_15),
    flag_equivalent("cal3d_online", "{p}_cal3d_online_refit", "state->calibrated"),
    *(local_flag_equivalent("cal3d_online", "{p}_cal3d_online_refit", name, f"{name} = [1u -> 2u];")
      for name in ("found", "usable")),
    Equivalent(
        "cal3d_online", "{p}_cal3d_online_bin", ("if (v[face] [< -> <=] 0) {", "if (v[face] < [0 -> 1]) {"),
        "the test differs from `< 0` only at v[face] = 0, and it sits inside `top != 0u` with top = |v[face]|",
        "symbolic (the mutant's function: top, its guard, the one sign test of v[face])",
        _online_top_axis_is_not_zero),
    box_tie_equivalent("cal3d_online", "{p}_cal3d_online_add", "box_min", "box_max"),
    *(Equivalent(
        "cal3d_online", function, (f"for ({var} = 0u; {var} [< -> <=] {{P}}_CAL3D_BINS; {var}++) {{",),
        "the extra bin 96 tests bit 0 of filled[3], one past the array: fresh[0], the struct's next member, which "
        "the refit (the only caller) has cleared before: undefined behaviour (an index one past an array) that "
        "UBSan reports, but no sample is added",
        "symbolic (the refit's text: its clearing of fresh before every call; the manifest's member order) and "
        "refits of states with every fresh bit set, bytes compared",
        _online_error_scans_after_the_fresh_bits_are_cleared)
      for function, var in (("{p}_cal3d_online_error", "b"), ("{p}_cal3d_online_change", "bin"))),
    Equivalent(
        "wmm_table", "{p}_wmm_table_blend",
        ("if ((offset [>= -> >] -(int64_t)limit) && (offset <= (int64_t)limit)) {",
         "if ((offset >= -(int64_t)limit) && (offset [<= -> <] (int64_t)limit)) {"),
        "they decide differently only at offset = -limit or +limit, where the branch taken instead stores -limit "
        "or keeps the initial limit: the same value",
        "symbolic (the mutant's blend: its initial result, its one other store, its two callers' positive "
        "limits)", _wmm_blend_bounds_give_the_bound),
    Equivalent(
        "wmm_table", "{p}_wmm_table_at",
        ("if ((latitude_e7 [>= -> >] -900000000) && (latitude_e7 <= 900000000) &&",
         "if ((latitude_e7 >= -[900000000 -> 900000001]) && (latitude_e7 <= 900000000) &&",
         "if ((latitude_e7 >= -[900000000 -> 899999999]) && (latitude_e7 <= 900000000) &&",
         "if ((latitude_e7 >= -900000000) && (latitude_e7 [<= -> <] 900000000) &&",
         "if ((latitude_e7 >= -900000000) && (latitude_e7 <= [900000000 -> 900000001]) &&",
         "if ((latitude_e7 >= -900000000) && (latitude_e7 <= [900000000 -> 899999999]) &&"),
        "they decide differently only at +-90 degrees and 1e-7 degree beside it, all in the polar caps the "
        "table leaves out (it spans -60 to 75 degrees): the latitude test after it rejects them either way "
        "(no sum overflows there)",
        "the differing set: latitudes +-90 degrees and two 1e-7 steps either side, at 145 longitudes, every "
        "output field compared", _wmm_latitudes_at_the_poles),
    Equivalent(
        "wmm_table", "{p}_wmm_table_at",
        ("wx, wy, -[16384 -> 16385], 16384);", "wx, wy, -[16384 -> 16383], 16384);",
         "wx, wy, -16384, [16384 -> 16385]);", "wx, wy, -16384, [16384 -> 16383]);",
         "wx, wy, [0 -> 1], 65535) * 2u;", "wx, wy, 0, [65535 -> 65536]) * 2u;", "wx, wy, 0, [65535 -> 65534]) * 2u;"),
        "the inclination and field channels' final clamps act only on a blend beyond the range; a blend lies "
        "between its cell's corner values, and this table's are within -15 928 .. 15 799 and 11 015 .. 33 465 "
        "(field / 2 nT): no bound one step tighter or looser is met",
        "the mutant's tables read from its source (every node within [-16383, 16383], [1, 65534]), and the "
        "lookups at every node and cell centre, every output field compared", _wmm_channel_clamps_never_reached),
    Equivalent(
        "wmm_table", "{p}_wmm_table_clamp", ("if (r [< -> <=] lo) {",),
        "it decides differently only at r = lo, where it stores lo, the value r holds",
        "symbolic (the mutant's function holds the comparison and its one assignment once)",
        _stores_the_same_on_a_tie("wmm_table", "{p}_wmm_table_clamp", "    if (r <= lo) {\n        r = lo;\n    }")),
    Equivalent(
        "wmm_table", "{p}_wmm_table_plain",
        ("const int32_t offset = {p}_wmm_table_blend(v01 - v00, v10 - v00, v11 - v00, wx, wy, [65535 -> 65536]);",),
        "the plain channels' corners are int16 and uint16 table values: their differences, and the blend between "
        "them, lie within +-65535, which a clamp at +-65536 leaves as one at +-65535 does",
        "symbolic (the mutant's two calls of plain and its tables' element types) and the lookups at every node "
        "and cell centre, every output field compared", _wmm_plain_differences_within_16_bits),
    Equivalent(
        "cal3d", "{p}_cal3d_fit", _basis_table_sites(),
        "the least-squares basis table: lc_cal_num's Gram entry reads the exponents and signs of a basis "
        "function's terms below its count only (a change to an unused slot is never read), and a sign only "
        "through whether the product of two signs is negative (1 -> 2 and -1 -> -2 keep every product's sign)",
        "symbolic (both tables parsed: exactly one literal differs, in an unread slot or a read sign keeping its "
        "sign; lc_cal3d_fit copies rows whole; lc_cal_num.c reads ->sign[ and ->exponent[ only in "
        "lc_cal_num_gram_entry's loops below a->terms, b->terms, and the signs only in `sign * sign < 0`)",
        _cal3d_basis_unread_or_same_sign),
    *(Equivalent(
        "cal3d", function, changes,
        "range limits no admitted fit comes near: Newton-Schulz runs on A = Q / 2 only after Q is shown positive "
        "definite with trace 3 and det Q >= 1/16, so every eigenvalue of A is in [1/72, 3/2); Y, Z and T are "
        "polynomials in A whose eigenvalues go monotonically from lambda, 1, (3 - lambda) / 2 to sqrt(lambda), "
        "lambda^-1/2 and 1, so no entry passes sqrt(72) < 9 (the limit is 64: 2^36 in Q30); |Z d| in Q15 stays "
        "below 9 x 3 x 2^15 < 2^24, the extent below 2^32 x 2^22 / 46341 < 2^58, sqrtm(Q) sqrt 2 below 2^31 < 2^37: "
        "the clamps and the overflow flag of the products never act, and a limit moved by one, a comparison made "
        "non-strict or the flag's store changed decides nothing",
        "sampled at the admitted shapes' edges: ellipsoids with the eigenvalues of CAL3D_SHAPES (det Q just "
        "above 1/16, the smallest eigenvalue near 1/36), rotated, at fields of 40 counts to full scale, every "
        "model and radius 1, 8192, 16384: status, params and report bytes compared", _cal3d_fits_agree)
      for function, changes in (
          ("", ("#define {P}_CAL3D_NS_LIMIT [68719476736LL -> 68719476737LL]",
                "#define {P}_CAL3D_NS_LIMIT [68719476736LL -> 68719476735LL]")),
          ("{p}_cal3d_clamp", ("if (r [> -> >=] limit) {", "[r = limit; -> ;]", "} else if (r [< -> <=] -limit) {",
                               "[r = -limit; -> ;]")),
          ("{p}_cal3d_matmul", (
              "if ({p}_cal_num_wide_scale(&sum, 30, {P}_CAL3D_NS_LIMIT [- -> +] 1, &out[i]) == 0u) {",
              "if ({p}_cal_num_wide_scale(&sum, 30, {P}_CAL3D_NS_LIMIT - [1 -> 2], &out[i]) == 0u) {",
              "if ({p}_cal_num_wide_scale(&sum, 30, {P}_CAL3D_NS_LIMIT - [1 -> 0], &out[i]) == 0u) {",
              "[*ok = 0u; -> ;]", "*ok = [0u -> 1u];")),
          ("{p}_cal3d_coverage", (
              "zd = {p}_cal3d_clamp({p}_round_shift64(zd, 15u), [16777216LL -> 16777217LL]);",
              "zd = {p}_cal3d_clamp({p}_round_shift64(zd, 15u), [16777216LL -> 16777215LL]);",
              "[288230376151711744LL -> 288230376151711745LL]);", "[288230376151711744LL -> 288230376151711743LL]);")),
          ("{p}_cal3d_fit", (
              "gain[i] = {p}_cal_num_md((int64_t)radius * {p}_cal3d_clamp(s, {P}_CAL3D_NS_LIMIT * [2 -> 3]),",
              "gain[i] = {p}_cal_num_md((int64_t)radius * {p}_cal3d_clamp(s, {P}_CAL3D_NS_LIMIT * [2 -> 1]),")))),
    store_tie_equivalent(
        "cal3d", "{p}_cal3d_add",
        ("if ((state->count == 0u) || (d [< -> <=] state->min[j])) {",
         "if ((state->count == 0u) || (d [> -> >=] state->max[j])) {"),
        ("            if ((state->count == 0u) || (d <= state->min[j])) {\n                state->min[j] = d;\n",
         "            if ((state->count == 0u) || (d >= state->max[j])) {\n                state->max[j] = d;\n"),
        "decides differently only when the projection equals the extreme, where it stores the value the extreme "
        "holds"),
    *(Equivalent(
        "cal3d", function, (change,),
        "det Q is range-tested only after q00 > 0, q00 q11 - q01^2 > 0 and det Q > 0 (Q positive definite), and a "
        "positive definite Q of trace 3 has det Q <= (trace / 3)^3 = 1, 2^48 in Q48 (three roundings add at most "
        "2): never near the upper limit 4 (2^50), so the limit moved by one or the test made non-strict decides "
        "nothing",
        "symbolic (the mutant's fit tests q[0], adj[5] and det <= 0 first, then the range)",
        _cal3d_fit_holds("if ((q[0] <= 0) || (adj[5] <= 0) || (det <= 0)) {",
                         "{P}_CAL3D_Q24 + dev[0], {P}_CAL3D_Q24 + dev[1], ({P}_CAL3D_Q24 - dev[0]) - dev[1] };"))
      for function, change in (
          ("", "#define {P}_CAL3D_DET_MAX [1125899906842624LL -> 1125899906842625LL]"),
          ("", "#define {P}_CAL3D_DET_MAX [1125899906842624LL -> 1125899906842623LL]"),
          ("{p}_cal3d_fit",
           "} else if ((ok == 0u) || (det < {P}_CAL3D_DET_MIN) || (det [> -> >=] {P}_CAL3D_DET_MAX)) {"))),
    Equivalent(
        "cal3d", "{p}_cal3d_fit", ("[centre[i] = 0; -> ;]", "centre[i] = [0 -> 1];"),
        "the centre out of range clears ok, and with ok cleared the fit returns ERR_RANGE right after the loop "
        "without reading centre[] (the loop itself only writes it): the value stored there is never read",
        "symbolic (the mutant's fit holds the loop's store and `if (ok == 0u)` -> ERR_RANGE right after the loop, "
        "whose else branch and the status == OK block after it are the only reads of centre[])",
        _cal3d_fit_holds("                    centre[i] = -sum;\n",
                         "                }\n                if (ok == 0u) {\n"
                         "                    status = {P}_CAL_ERR_RANGE;\n"
                         "                } else {\n                    /* k = c' Q c - G")),
    box_tie_equivalent("cal_fit", "{p}_cal_minmax_add", "min", "max"),
    box_tie_equivalent("cal_fit", "{p}_cal_ellipse_add", "min", "max", indent=12),
    Equivalent(
        "cal_fit", "{p}_cal_minmax_finish", ("int64_t widest = [0 -> 1];",),
        "the widest span is read (num) only on a finish that returns OK, which needs every calibrated span >= 2 "
        "(else ERR_DEGENERATE): max(1, spans) = max(0, spans) there",
        "finishes of a grid of states (spans -2 to 65535 on every axis, both axis counts, radii 0, 1, 8192): "
        "every status and params struct compared", _minmax_finishes_agree),
    Equivalent(
        "cal_fit", "{p}_cal_minmax_finish", ("if ((i [< -> <=] (uint32_t)axes) && (span[i] > widest)) {",),
        "adds span[axes] to the widest: with 3 axes the loop ends first; with 2 it is the z span, and a finish "
        "that goes on passed the level check 4 z^2 <= x span * y span <= widest^2, so the z span is at most "
        "half the widest (with a radius num is replaced anyway)",
        "finishes of the grid, z spans at the level check's threshold -1, 0, +1 and beyond: every status and "
        "params struct compared", _minmax_finishes_agree),
    Equivalent(
        "cal_fit", "{p}_cal_minmax_finish", ("int64_t gain[3] = { [0 -> 1] };", "int64_t ratio2 = [0 -> 1];"),
        "the initial value (gain[0], ratio2) is overwritten before any read: muldiv stores its result on every "
        "path (gain[0] at i = 0, axes being 2 or 3 there; ratio2 before its square root)",
        "symbolic (muldiv's text: the store precedes its test, one return) and the grid's finishes compared",
        lambda original, mutant: _muldiv_stores_its_result(mutant) and _minmax_finishes_agree(original, mutant)),
    Equivalent(
        "cal_fit", "{p}_cal_minmax_finish", ("int16_t entry[4] = { [0 -> 1] };", "uint8_t shift = [0u -> 1u];"),
        "the initial value (entry[0], shift) is overwritten before any read: quantise stores *shift first and "
        "entries 0..3 where it succeeds; where it fails the finish returns ERR_RANGE and reads neither",
        "symbolic (quantise's text, the finish's test of its return) and the grid's finishes compared",
        _minmax_quantise_writes),
    Equivalent(
        "cal_fit", "{p}_cal_minmax_finish", ("int64_t ordered[4] = { [0 -> 1] };",),
        "the initial value (ordered[0]) is overwritten by gain[0] before quantise, its only reader",
        "symbolic (the finish's text: every use of ordered, the assignment between the declaration and the "
        "call) and the grid's finishes compared", _minmax_ordered_0_assigned),
    Equivalent(
        "cal_fit", "{p}_cal_minmax_finish", ("int32_t offset[3] = { [0 -> 1] };",),
        "the initial value (offset[0]) is overwritten before any read: offset[i] is set for i < axes, axes "
        "being 2 or 3 there",
        "the grid's finishes (both axis counts, z offsets 0 and the z level): every params struct compared",
        _minmax_finishes_agree),
    Equivalent(
        "cal_fit", "", ("#define {P}_CAL_FIT_K_TOTAL_LIMIT [281474976710656LL -> 281474976710657LL]",),
        "differs only at k + sqrt(det Q) V^2 = 2^48 exactly, where the original refuses (ERR_RANGE) and the "
        "mutant takes the root of (uint64_t)2^48 << 16 = 2^64, which wraps to 0: the scale's division by a root "
        "of 0 fails and the status is ERR_RANGE as well",
        "symbolic (the mutant's text: the define's one use, the root's shift, the scale's muldiv by the root, "
        "the refusal on a cleared ok with nothing between; muldiv fails for c <= 0)",
        k_total_limit_at_the_wrap("281474976710657LL", "(k_total >= {P}_CAL_FIT_K_TOTAL_LIMIT)")),
    Equivalent(
        "cal_fit", "{p}_cal_fit_map", ("if ((ok == 0u) || (k_total [>= -> >] {P}_CAL_FIT_K_TOTAL_LIMIT)) {",),
        "differs only at k + sqrt(det Q) V^2 = 2^48 exactly: the define's +1 above",
        "symbolic, as for the define's +1 (the guard's text instead of the define's)",
        k_total_limit_at_the_wrap("281474976710656LL", "(k_total > {P}_CAL_FIT_K_TOTAL_LIMIT)")),
    Equivalent(
        "cal_fit", "{p}_cal_fit_map", ("int64_t trace2 = [0 -> 1];", "int64_t mean_z = [0 -> 1];"),
        "overwritten before any read: muldiv stores its result on every path",
        "symbolic (muldiv's text) and the fit_map harness's range-guard and mean cases, outputs compared",
        lambda original, mutant: _muldiv_stores_its_result(mutant) and _fit_map_agree(original, mutant)),
    Equivalent(
        "cal_fit", "{p}_cal_fit_map", ("[ok = 0u; -> ;]                       /* no mean of int16 samples */",
                                       "ok = [0u -> 1u];                       /* no mean of int16 samples */"),
        "without a mean in range k_total keeps 0, its initial value: the root of 0 << 16 is 0 and the scale's "
        "division by it fails and clears ok: ERR_RANGE as before, nothing written",
        "symbolic (the mutant's text: k_total's two stores, the root and the scale's division) and the fit_map "
        "harness's mean cases (at and beyond +-2^23, no samples), outputs compared", _fit_map_mean_refusal_kept),
    Equivalent(
        "cal_fit", "{p}_cal_fit_map", ("if (lambda [<= -> <] 0) {", "if (lambda <= [0 -> 1]) {",
                                       "[status = {P}_CAL_ERR_NOT_ELLIPSE; -> ;]"),
        "(lambda's test and store only) unreachable: a conic that passed the axis-ratio check has lambda_min >= "
        "det Q / tr Q >= 256 tr Q / 16900 >= 2^-6 (tr Q = 1 + B > 1), about 2^18 in Q24, far above 1",
        "symbolic (the mutant's text: the change is lambda's block) and the fit_map harness on conics of axis "
        "ratio 8 (every A from -4 to 4, both B, +-2 LSB), outputs compared", _fit_map_lambda_never_small),
    Equivalent(
        "cal_fit", "{p}_cal_fit_map", ("int16_t entry[4] = { [0 -> 1] };", "uint8_t shift = [0u -> 1u];"),
        "the initial value (entry[0], shift) is overwritten before any read: quantise stores *shift first and the "
        "entries where it succeeds; where it fails the map returns ERR_RANGE and reads neither",
        "symbolic (quantise's text, the map's test of fits) and the fit_map harness's cases compared",
        _fit_map_quantise_writes),
    Equivalent(
        "cal_fit", "{p}_cal_ellipse_finish",
        tuple(change for i, (pq, fmt) in enumerate(ELLIPSE_BASIS_ROWS)
              for change in _basis_row_changes(pq, fmt, i == len(ELLIPSE_BASIS_ROWS) - 1)),
        "an exponent of a term beyond the row's one term (terms = 1u), or a sign (0, 1 and 2 are all >= 0): the "
        "Gram entry reads exponents of terms 0..terms-1 only, and a sign only through sign * sign < 0",
        "symbolic (the numeric helpers' text: the one reader of exponents and signs, its loops and its sign "
        "test; every basis row has one term) and the finishes of three level turns, outputs compared",
        _unused_basis_fields),
    Equivalent(
        "cal_fit", "{p}_cal_ellipse_finish",
        ("{ 1u, { { 2u, 0u, 0u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, [0u -> 1u] }",),
        "the target's format: the last basis function is the target (its coefficient fixed to 1), and solve "
        "reads the formats of the solved coefficients only (basis[i].format for i < size - 1)",
        "symbolic (solve's text: its one read of a format, in the loop over i < last = size - 1; the finish's "
        "call with its six rows and size 6u) and the finishes of three level turns, outputs compared",
        _ellipse_target_format_unread),
    Equivalent(
        "cal_fit", "{p}_cal_ellipse_finish", ("int64_t pivot = [0 -> 1];", "int32_t expo_last = [0 -> 1];"),
        "solve's last pivot and exponent are not used by the 2-D fit, and solve stores 0 through both pointers "
        "first: the initial value is overwritten before any read",
        "symbolic (the finish names them only in their declarations and solve's call; solve's first use of "
        "*pivot and *expo_last is a store of 0) and the finishes of three level turns, outputs compared",
        _ellipse_solve_outputs_unread),
    Equivalent(
        "cal_fit", "{p}_cal_fit_map", ("uint8_t ok = [1u -> 2u];",), "ok is a local flag: every use of it "
        "compares it with 0u or clears it, here or through the pointer md and add get",
        "symbolic: every use of ok in the mutant's function is its declaration, a store of 0u, a comparison "
        "with 0u or &ok; every store through *ok in the numeric helpers is 0u", _fit_map_ok_is_a_flag),
    Equivalent(
        "cal_fit", "{p}_cal_fit_map", ("[status = {P}_CAL_ERR_RANGE; -> ;]",),
        "(the range guard's store only) a conic beyond a range guard then keeps det4 = 0, its initial value "
        "(set only in the guard's else branch), and the centre's first division by det4 fails: ERR_RANGE at the "
        "centre guard, the same status, nothing written",
        "symbolic (the mutant's text: the guard's block, det4's two stores, the centre's divisions by det4; "
        "muldiv fails for c <= 0) and conics beyond each guard through the fit_map harness, outputs compared",
        _fit_map_range_refusal_kept),
    *(Equivalent(
        "cal_num", "{p}_cal_num_recentre", (change,),
        "solve, the re-centring's only caller, refuses every centre beyond +-32768 (ERR_RANGE) before it calls it, "
        "so the clamp (stated for analysers) never changes c: each of these makes it store at most the value c "
        "already holds (at c = +-32768) or changes only what it does beyond +-32768",
        "symbolic (recentre called once, after solve's range check; the change inside the clamp) and exhaustive "
        "(the mutated clamp evaluated for every centre -32768..32768 leaves each unchanged)",
        _num_centre_clamp_is_a_no_op) for change in NUM_CLAMP_CHANGES),
    Equivalent(
        "cal_num", "{p}_cal_num_recentre", NUM_BINOMIAL_UNREAD,
        "the binomial table is read only as binomial[e][i] with 1 <= e <= 4 and i < e: row 0 and the entries on "
        "and above the diagonal are never read",
        "symbolic (one entry changed, at row 0 or column >= row; the one read inside the two loops)",
        _num_binomial_entry_never_read),
    _num_one_form(
        "{p}_cal_num_recentre", "the 2-variable table is read only when nvar = 2, where m < sums = 15: m % 16 = m",
        (("exponent[k] = (uint32_t)exponent2[m % [15u -> 16u]][k];", "exponent2[m % 15u]", "exponent2[m % 16u]"),)),
    _num_one_form(
        "{p}_cal_num_muldiv", "the sign test differs only when a or b is 0, where the product is 0 and the quotient "
        "floor((c / 2) / c) is 0, and -(int64_t)0 = 0; `c >= 0` differs only at c = 0, where d = 0 and the unsigned "
        "hi < d is false", NUM_ZERO_SIGN_SITES + (
            ("if ((c [> -> >=] 0) && (hi < d)) {", "if ((c > 0) && (hi < d))", "if ((c >= 0) && (hi < d))"),)),
    _num_one_form(
        "{p}_cal_num_sqrt", "differs only at value = 0, where the root is isqrt(0) = 0, the value result already holds",
        (("if (value [> -> >=] 0) {", "if (value > 0) {", "if (value >= 0) {"),)),
    Equivalent(
        "cal_num", "{p}_cal_num_digit",
        ("uint64_t q = [0U -> 1U];", "uint64_t rhat = [0U -> 1U];",
         "if (vn1 != [0U -> 1U]) {                 /* always: vn is normalised; stated for analysers */"),
        "digit is called only by divide, with vn = v << (64 - bitlen(v)) for v = c > 0 (muldiv's guard): vn's top "
        "bit is set, so vn1 >= 2^31 is neither 0 nor 1, the guarded block always runs, and q and rhat are assigned "
        "there before any read",
        "symbolic (the mutant's digit is the original's with one of these changes; divide's normalisation; divide's "
        "one call inside muldiv's `c > 0`)", _num_divisor_normalised),
    Equivalent(
        "cal_num", "{p}_cal_num_divide", ("uint64_t q = [0U -> 1U];",),
        "divide is called only by muldiv inside `c > 0`, with v = c: bits != 0, and q is assigned in that block "
        "before the return",
        "symbolic (as digit's: the mutant's divide is the original's with q = 1U; the one call inside `c > 0`)",
        _num_divisor_normalised),
    Equivalent(
        "cal_num", "{p}_cal_num_digit",
        ("for (k = 0u; k < [2u -> 3u]; k++) {", "for (k = 0u; k [< -> <=] 2u; k++) {",
         "if ((rhat [<= -> <] 0xFFFFFFFFU) && ((q > 0xFFFFFFFFU) || ((q * vn0) > ((rhat << 32U) | next)))) {",
         "if ((rhat <= [0xFFFFFFFFU -> 0xFFFFFFFEU]) && ((q > 0xFFFFFFFFU) || ((q * vn0) > ((rhat << 32U) | next)))) {",
         "if ((rhat <= 0xFFFFFFFFU) && ((q > [0xFFFFFFFFU -> 0x100000000U]) || ((q * vn0) > ((rhat << 32U) | next)))) {",
         "const uint64_t vn0 = vn & [0xFFFFFFFFU -> 0xFFFFFFFEU];"),
        "Knuth's estimate is at most 2 too large (TAOCP 4.3.1, Theorem B) and the test is exact (with rhat < 2^32, "
        "q vn0 > rhat 2^32 + next says q vn > un 2^32 + next): after two rounds q is the digit and a third round's "
        "test is false; at rhat = 2^32 - 1, q <= 2^32 - 1 (q >= 2^32 leaves rhat < vn1), where q vn0 <= (2^32 - "
        "1)^2 < rhat 2^32, so the test is false either way; at q = 2^32 (always too large) the exact test is true "
        "too; vn = c << s with c < 2^63, so s >= 1 and vn0 is even",
        f"symbolic (the mutant's digit is the original's with one of these changes) and a run: muldiv on "
        f"{NUM_MULDIV_CASES} draws (every digit pattern of the quotient, every normalisation and top digit of the "
        "divisor) on both libraries, (ok, result) compared",
        _num_digit_by_run((
            ("for (k = 0u; k < 2u; k++) {", "for (k = 0u; k < 3u; k++) {"),
            ("for (k = 0u; k < 2u; k++) {", "for (k = 0u; k <= 2u; k++) {"),
            ("if ((rhat <= 0xFFFFFFFFU) &&", "if ((rhat < 0xFFFFFFFFU) &&"),
            ("if ((rhat <= 0xFFFFFFFFU) &&", "if ((rhat <= 0xFFFFFFFEU) &&"),
            ("((q > 0xFFFFFFFFU) ||", "((q > 0x100000000U) ||"),
            ("const uint64_t vn0 = vn & 0xFFFFFFFFU;", "const uint64_t vn0 = vn & 0xFFFFFFFEU;")))),
    Equivalent(
        "cal_num", "{p}_cal_num_store",
        ("static const {P}_ROM uint8_t at[6] = { [0u -> 1u], 1u, 2u, 4u, 5u, 8u };",
         "static const {P}_ROM uint8_t mirror[6] = { [0u -> 1u], 3u, 6u, 4u, 7u, 8u };",
         "static const {P}_ROM uint8_t at[6] = { 0u, 1u, 2u, [4u -> 5u], 5u, 8u };",
         "static const {P}_ROM uint8_t mirror[6] = { 0u, 3u, 6u, [4u -> 5u], 7u, 8u };"),
        "a diagonal entry (m00, m11) is stored twice, through at[] and through mirror[]; the changed one of the two "
        "now writes matrix[1] (matrix[5]), which the next entry, m01 (m12), overwrites: the same matrix",
        "a run: store on memory of 0xA5 bytes (struct and 16 bytes after it) with distinct values, bytes compared "
        "(store's writes do not depend on the values, so one run shows every one)", _num_store_same_bytes),
    Equivalent(
        "cal_num", "{p}_cal_num_quantise", ("int16_t candidate[6] = { [0 -> 1] };",),
        "the entries are copied from candidate[0..count - 1] only when fits is still set, and a pass leaves it set "
        "only when it wrote every one of them: the initial values are never read",
        "symbolic (the mutant's quantise is the original's with the initial value 1; each i writes candidate[i] or "
        "clears fits)", _num_quantise_candidates_written_first),
    local_flag_equivalent("cal_num", "{p}_cal_num_quantise", "fits", "uint8_t fits = [1u -> 2u];"),
    Equivalent(
        "cal_num", "", ("#define {P}_CAL_NUM_TRIANGLE [55u -> 56u]",),
        "the size of solve's local l[] only: one entry longer, never read (tri(i, j) < 55 for i, j < 10)",
        "symbolic (the macro's one use is l[]'s size)", _num_triangle_larger),
    _num_one_form(
        "{p}_cal_num_product", "the sign test differs only when a or b is 0, where the product is 0 and its negation "
        "modulo 2^128 is 0 (negate: lo = 0, hi = ~0 + 1 = 0)", NUM_ZERO_SIGN_SITES),
    _num_one_form(
        "{p}_cal_num_wide_times", "differs only at factor = 0, where the product is 0 and its negation modulo 2^128 "
        "is 0", (("if (factor [< -> <=] 0) {", "if (factor < 0) {", "if (factor <= 0) {"),
                 ("if (factor < [0 -> 1]) {", "if (factor < 0) {", "if (factor < 1) {"))),
    _num_one_form(
        "{p}_cal_num_wide_scale", "e = 1 takes the first branch (0 < e < 128): the else-if sees only e <= 0 and "
        "e >= 128, where `e <= 1` and `e <= 0` agree",
        (("} else if (e <= [0 -> 1]) {", "} else if (e <= 0) {", "} else if (e <= 1) {"),)),
    _num_one_form(
        "{p}_cal_num_wide_scale", "sign is compared with hi only in a conjunction with -2^31 <= v <= 2^31 (v = "
        "(int64_t)lo), where bits 62 and 63 of lo agree and both shifts give the same word; where they differ |v| "
        ">= 2^62 and the conjunction is false either way; the next branch does not read sign",
        (("const uint64_t sign = {p}_cal_num_sar(value->lo, [63U -> 62U]);", "_cal_num_sar(value->lo, 63U);",
          "_cal_num_sar(value->lo, 62U);"),)),
    _num_one_form(
        "{p}_cal_num_solve", "expo[a] (a < size) is written by the Gram matrix and y[i] (i < last) by back "
        "substitution before any read, and both are read only after those succeeded; the centred sums below `sums` "
        "are overwritten by the copy that follows, those from `sums` on are never read (the re-centring and the "
        "Gram entries index only sums of degree <= 4 in nvar variables); a longer y[] is never read beyond 9",
        (("int64_t y[{P}_CAL_NUM_MAX_BASIS [- -> +] 1u];", "y[{P}_CAL_NUM_MAX_BASIS - 1u];",
          "y[{P}_CAL_NUM_MAX_BASIS + 1u];"),
         ("for (i = [0u -> 1u]; i < {P}_CAL_NUM_MAX_BASIS; i++) {", "for (i = 0u; i < {P}_CAL_NUM_MAX_BASIS; i++) {",
          "for (i = 1u; i < {P}_CAL_NUM_MAX_BASIS; i++) {"),
         ("[expo[i] = 0; -> ;]", "expo[i] = 0;", ";"), ("expo[i] = [0 -> 1];", "expo[i] = 0;", "expo[i] = 1;"),
         ("[y[i] = 0; -> ;]", "y[i] = 0;", ";"), ("y[i] = [0 -> 1];", "y[i] = 0;", "y[i] = 1;"),
         ("if (i < ({P}_CAL_NUM_MAX_BASIS - [1u -> 2u])) {", "_CAL_NUM_MAX_BASIS - 1u)) {",
          "_CAL_NUM_MAX_BASIS - 2u)) {"),
         *((f"[centred[i].{w} = 0U; -> ;]", f"centred[i].{w} = 0U;", ";") for w in ("lo", "hi")),
         *((f"centred[i].{w} = [0U -> 1U];", f"centred[i].{w} = 0U;", f"centred[i].{w} = 1U;") for w in ("lo", "hi")))),
    _num_one_form(
        "{p}_cal_num_solve", "solve's `sums` decides only `i < sums` for i < 35: for nvar = 3 any value >= 35 (36, "
        "or 15 - 20 wrapped) copies all 35, and for nvar = 2 both give 15",
        (("const uint32_t sums = 15u + ([20u -> 21u] * (nvar - 2u));", "15u + (20u * (nvar - 2u));",
          "15u + (21u * (nvar - 2u));"),
         ("const uint32_t sums = 15u [+ -> -] (20u * (nvar - 2u));", "15u + (20u * (nvar - 2u));",
          "15u - (20u * (nvar - 2u));"))),
    _num_one_form(
        "{p}_cal_num_back", "y[i] is stored by muldiv (*result, 0 first) whenever the sums succeeded; otherwise "
        "the status is ERR_DEGENERATE and y is read only by sums whose result no longer matters (the flag is "
        "cleared) and never by solve; the inner loop from j = i adds L_ii y_i with y_i = 0 just stored, to an "
        "operand below 2^57 (never refused)",
        (("[y[i] = 0; -> ;]", "        y[i] = 0;\n        for (j", "        ;\n        for (j"),
         ("y[i] = [0 -> 1];", "        y[i] = 0;\n        for (j", "        y[i] = 1;\n        for (j"),
         ("[y[i] = 0; -> ;]", "                y[i] = 0;\n            }", "                ;\n            }"),
         ("y[i] = [0 -> 1];", "                y[i] = 0;\n            }", "                y[i] = 1;\n            }"),
         ("for (j = i + [1u -> 0u]; j < last; j++) {", "for (j = i + 1u; j < last; j++)", "for (j = i + 0u; j < last; j++)"))),
    *(Equivalent(
        "cal_num", function, ("uint8_t ok = [1u -> 2u];",),
        "ok is a local flag: compared only with 0u, cleared by add and chol_entry (which only store 0u through it)",
        "symbolic: every use of ok in the mutant's function is its declaration, an assignment of 0u, a comparison "
        "with 0u or `&ok` passed to add / chol_entry, whose one store through it is `*ok = 0u;`",
        _num_flag_cleared_only(function)) for function in ("{p}_cal_num_cholesky", "{p}_cal_num_back")),
    _num_one_form(
        "{p}_cal_num_cholesky", "the column loop runs only while ok is set and j < size - 1, so the pivot check has "
        "passed: acc >= 2^40 and L_jj = isqrt(acc) >= 2^20; with an int64 num, |num / L_jj| < 2^43 and muldiv "
        "never fails there (its refusal's `ok = 0u` is unreachable), and muldiv stores *result (0 first) on every "
        "path, so entry's initial value is never read",
        (("[ok = 0u; -> ;]", "&entry) == 0u) {\n                        ok = 0u;", "&entry) == 0u) {\n                        ;"),
         ("ok = [0u -> 1u];", "&entry) == 0u) {\n                        ok = 0u;",
          "&entry) == 0u) {\n                        ok = 1u;"),
         ("int64_t entry = [0 -> 1];", "int64_t entry = 0;", "int64_t entry = 1;"))),
    _num_one_form(
        "{p}_cal_num_chol_entry", "the result of a refused entry goes only into l[] after ok is cleared: the status "
        "is then ERR_DEGENERATE, after which solve reads nothing of l (pivot, back substitution) and the Cholesky "
        "loop computes nothing that reaches an output",
        (("int64_t result = [0 -> 1];", "int64_t result = 0;", "int64_t result = 1;"),)),
    _num_one_form(
        "{p}_cal_num_gram", "g is overwritten by wide_scale (*result, 0 first, on every path) while the status is OK; "
        "once it is not, the matrix is not read (solve skips Cholesky and everything after)",
        (("int64_t g = [0 -> 1];", "int64_t g = 0;", "int64_t g = 1;"),)),
    _num_one_form(
        "{p}_cal_num_gram", "the exponent's two branches agree at bits = 29: (29 - 29) / 2 = 0 = -((30 - 29) / 2); "
        "and expo[a] is assigned in the branch that goes on, while a refused diagonal makes the status "
        "ERR_DEGENERATE, after which expo is not read (no Gram entry, no Cholesky, no exponent out)",
        (("if (bits [>= -> >] 29) {", "if (bits >= 29) {", "if (bits > 29) {"),
         ("if (bits >= [29 -> 30]) {", "if (bits >= 29) {", "if (bits >= 30) {"),
         ("[expo[a] = 0; -> ;]", "        expo[a] = 0;\n        if (((diagonal", "        ;\n        if (((diagonal"),
         ("expo[a] = [0 -> 1];", "        expo[a] = 0;\n        if (((diagonal", "        expo[a] = 1;\n        if (((diagonal"))),
    Equivalent(
        "cal_num", "{p}_cal_num_gram_entry",
        ("if (((int32_t)a->sign[s] * (int32_t)b->sign[t]) [< -> <=] 0) {",
         "if (((int32_t)a->sign[s] * (int32_t)b->sign[t]) < [0 -> 1]) {"),
        "the loops run over the used terms (s < a->terms, t < b->terms), whose signs are +-1 (the header's basis "
        "contract; every caller's basis table): the product is +-1, never 0",
        "symbolic (the mutant's gram_entry is the original's with `<= 0` or `< 1`; every basis row of the "
        "library's callers of solve has signs +-1 on its used terms)", _num_term_signs_are_units),
    _num_one_form(
        "{p}_cal_num_divide", "rest is stored by the first digit call (its last statement, `*rest = ...`) before the "
        "second reads it; un10 = u0 << s with s = 64 - bitlen(c) >= 1 (c < 2^63), so its bit 0 is 0",
        (("uint64_t rest = [0U -> 1U];", "uint64_t rest = 0U;", "uint64_t rest = 1U;"),
         ("q0 = {p}_cal_num_digit(rest, un10 & [0xFFFFFFFFU -> 0xFFFFFFFEU], vn, &rest);", "un10 & 0xFFFFFFFFU, vn",
          "un10 & 0xFFFFFFFEU, vn"))),
    _num_one_form(
        "{p}_cal_num_scale", "they differ only at s = 62, where the doublings refuse every nonzero value (after "
        "61 doublings |scaled| >= 2^61) and leave 0 at 0: ok = (value == 0) and result 0, as the original",
        (("if (s [>= -> >] 62u) {", "if (s >= 62u) {", "if (s > 62u) {"),
         ("if (s >= [62u -> 63u]) {", "if (s >= 62u) {", "if (s >= 63u) {"))),
    Equivalent(
        "cal_num", "{p}_cal_num_scale", ("if (s > [62u -> 63u]) {",),
        "differs only at s = 63, where round_shift64(value, 63) is 0 for |value| < 2^62, and every call passes less: "
        "solve's y (|y| < 2^30) and lc_cal3d.c's pivot (<= 2^30 + 2^27)",
        "symbolic (the mutant's scale is the original's with `s > 63u`; every call of scale in the library passes "
        "y[i] or pivot)", _num_scale_values_below_2_62),
    _num_one_form(
        "{p}_cal_num_recentre", "power[0] is never read: the terms take power[e - i] with i < e, so e - i >= 1",
        (("[power[0] = 1; -> ;]", "power[0] = 1;", ";"), ("power[0] = [1 -> 2];", "power[0] = 1;", "power[0] = 2;"),
         ("power[0] = [1 -> 0];", "power[0] = 1;", "power[0] = 0;"))),
)


def generic(text: str, prefix: str) -> str:
    """text with the prefix written {p} / {P}."""
    return text.replace(f"{prefix}_", "{p}_").replace(f"{prefix.upper()}_", "{P}_")


def find_equivalent(m: Mutant, prefix: str, text: str) -> Equivalent | None:
    """The listing of mutant m of the file text, if any."""
    stem = m.file.removeprefix(f"{prefix}_").removesuffix(".c")
    change, function = generic(m.describe(text), prefix), generic(m.function, prefix)
    for listed in LISTED:
        if (listed.stem, listed.function) == (stem, function) and change in listed.changes:
            return listed
    return None
