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
import re
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Callable

import numpy as np

from ..bindings.api import Heading, Library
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


def _right_half_angles_avoid_180(original: Library, mutant: Library) -> bool:
    """lc_heading_signed receives atan2_32(y, x) with x >= 0 (pitch: x = sqrt(d_y^2 + d_z^2),
    roll: x = sqrt(d_x^2 + d_z^2)): an angle in [-90, 90] deg, never 32767 or 32768 (180 deg),
    the only values where the mutants decide differently. Checked on 200 000 pairs (y any
    int32, x >= 0; the axes, the int32 edges, |y| >> x) and pitch and roll compared."""
    rng = np.random.default_rng(180)
    ys = np.concatenate([rng.integers(-(2**31), 2**31, 100_000), rng.integers(-70000, 70000, 100_000)])
    xs = np.concatenate([rng.integers(0, 2**31, 100_000), rng.integers(0, 4, 100_000)])
    edge = [-(2**31), -(2**31) + 1, -1, 0, 1, 2**31 - 1]
    pairs = list(zip(ys.tolist(), xs.tolist())) + [(y, x) for y in edge for x in (0, 1, 2**31 - 1)]
    for y, x in pairs:
        a = original.atan2.atan2_32(int(y), int(x))
        if 16384 < a < 49152 or a != mutant.atan2.atan2_32(int(y), int(x)):
            return False
    vectors = np.random.default_rng(181).integers(-32768, 32768, (20_000, 3))
    a, b = original.heading.process(vectors, vectors[::-1]), mutant.heading.process(vectors, vectors[::-1])
    return all(np.array_equal(a[f], b[f]) for f in ("pitch", "roll"))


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


def _online_ratio_always_written(original: Library, mutant: Library) -> bool:
    """Symbolic, on the mutant's texts: <prefix>_cal_num_muldiv stores *result (0) at its top
    level before the test that decides success (its one return is at the end), and the
    error's ratio is read only after that call returned success; and the refits of
    _online_effects give the same bytes."""
    prefix = mutant.manifest["prefix"]
    muldiv = _function_text(mutant, "cal_num", "{p}_cal_num_muldiv")
    error = _function_text(mutant, "cal3d_online", "{p}_cal3d_online_error")
    store, test = muldiv.find("\n    *result = 0;\n"), muldiv.find("\n    if ((c > 0) && (hi < d)) {\n")
    written = 0 <= store < test and muldiv.count("return") == 1 and muldiv.count("*result = ") == 3
    reads = error.count("ratio")
    return (written and "    int64_t ratio = 1;\n" in error and reads == 4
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


def local_flag(stem: str, function: str, name: str):
    """A check for a local flag's non-zero constant replaced by another: in the mutant's
    function every use of `name` is an assignment of a constant or a comparison with 0u
    (symbolic)."""
    def check(original: Library, mutant: Library) -> bool:
        from .mutate import tokenize

        tokens = [t.text for t in tokenize(_function_text(mutant, stem, function))]
        uses = [i for i, t in enumerate(tokens) if t == name]
        for i in uses:
            after = tokens[i + 1:i + 3]
            if after[:1] == ["="] and after[1].rstrip("uU").isdigit():
                continue
            if after in (["==", "0u"], ["!=", "0u"]):
                continue
            return False
        return len(uses) > 2
    return check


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


# The function of the compass step that checks the calibration and holds the heading:
# compass_sample at d0b7a28, compass_stages since main split the step (52c9a99).
COMPASS_STEP_FUNCTIONS = ("compass_sample", "compass_stages")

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
    Equivalent(
        "cal3d_online", "{p}_cal3d_online_refit", ("found = [1u -> 2u];",),
        "found is a flag: its uses are assignments of constants and comparisons with 0u",
        "symbolic (the mutant's function: every use of found)", local_flag("cal3d_online", "{p}_cal3d_online_refit",
                                                                        "found")),
    Equivalent(
        "cal3d_online", "{p}_cal3d_online_refit", ("usable = [1u -> 2u];",),
        "usable is a flag: its uses are assignments of constants and comparisons with 0u",
        "symbolic (the mutant's function: every use of usable)", local_flag("cal3d_online", "{p}_cal3d_online_refit",
                                                                         "usable")),
    Equivalent(
        "cal3d_online", "{p}_cal3d_online_bin", ("if (v[face] [< -> <=] 0) {", "if (v[face] < [0 -> 1]) {"),
        "the test differs from `< 0` only at v[face] = 0, and it sits inside `top != 0u` with top = |v[face]|",
        "symbolic (the mutant's function: top, its guard, the one sign test of v[face])",
        _online_top_axis_is_not_zero),
    Equivalent(
        "cal3d_online", "{p}_cal3d_online_add",
        ("if (raw[i] [< -> <=] state->box_min[i]) {", "if (raw[i] [> -> >=] state->box_max[i]) {"),
        "decides differently only when the sample equals the box's end, where it stores the value the end holds",
        "symbolic (the mutant's function holds the comparison and its one assignment once)",
        lambda original, mutant: any(_stores_the_same_on_a_tie("cal3d_online", "{p}_cal3d_online_add", block)(
            original, mutant) for block in (
                "        if (raw[i] <= state->box_min[i]) {\n            state->box_min[i] = raw[i];\n        }\n",
                "        if (raw[i] >= state->box_max[i]) {\n            state->box_max[i] = raw[i];\n        }\n"))),
    *(Equivalent(
        "cal3d_online", function, (f"for ({var} = 0u; {var} [< -> <=] {{P}}_CAL3D_BINS; {var}++) {{",),
        "the extra bin 96 tests bit 0 of filled[3], one past the array: fresh[0], the struct's next member, which "
        "the refit (the only caller) has cleared before: undefined behaviour (an index one past an array) that "
        "UBSan reports, but no sample is added",
        "symbolic (the refit's text: its clearing of fresh before every call; the manifest's member order) and "
        "refits of states with every fresh bit set, bytes compared",
        _online_error_scans_after_the_fresh_bits_are_cleared)
      for function, var in (("{p}_cal3d_online_error", "b"), ("{p}_cal3d_online_change", "bin"))),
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
