"""Where the compass step's estimated cycles go, per function (issue 18):

    python -m benchmarks.profile [CONFIG]     # default M3-O2, the committed library

The step is run as the benchmark runs it (kernels.OurCompass: 64 warm-up steps, then 64
measured ones on the same inputs); each measured trace is cut into runs of consecutive
instructions of one function (by symbol address) and every run priced by the timing
model on its own, so a callee's figure is its own instructions (its callees apart) and
the sum is within a few cycles of the step's (pipeline effects across a call are lost)."""
from __future__ import annotations

import bisect
import json
import sys
from pathlib import Path

import numpy as np

from . import build, cmsis_source, emulator, kernels as K, timing_model as tm

LIBRARY = Path(__file__).resolve().parents[1] / "libcompass"


def profile(library: Path, config: str) -> tuple[list[int], dict]:
    manifest = json.loads((library / "manifest.json").read_text())
    cfg = next(c for c in build.CONFIGS if c.name == config)
    m = emulator.Machine(build.build_image(cfg, manifest, library, cmsis_source.source_dir()).elf, cfg.core)
    funcs = sorted((a, s, n) for n, (a, s, t) in m.symbols.items() if t == "STT_FUNC" and s)
    starts = [f[0] for f in funcs]

    def owner(addr: int) -> str:
        i = bisect.bisect_right(starts, addr) - 1
        return funcs[i][2] if i >= 0 and addr < funcs[i][0] + funcs[i][1] else "?"

    step = K.OurCompass.for_kernel("compass", manifest["kernels"]["compass"], manifest, None)
    m.reset_heap()
    rng = np.random.default_rng(K.SEED)
    before, out = step.prepare(m), m.alloc(256)
    per: dict = {}
    total = [0, 0]
    for i in range(2 * K.WARMUP):
        mag, acc = K.compass_inputs(rng)
        r = m.call(step.step, *before, m.array_i16(mag), m.array_i16(acc), out, count=i >= K.WARMUP)
        if i < K.WARMUP:
            continue
        total = [total[0] + r.cost.instructions, total[1] + r.cost.hi]
        runs: list = []
        for ev in m.events(m.last_trace):
            name = owner(ev.insn.address)
            if not runs or runs[-1][0] != name:
                runs.append((name, []))
            runs[-1][1].append(ev)
        for name, events in runs:
            c = tm.price(cfg.core, events)
            p = per.setdefault(name, [0, 0])
            p[0] += c.instructions
            p[1] += c.hi
    return total, per


def main(argv=None) -> int:
    config = (argv if argv is not None else sys.argv[1:] or ["M3-O2"])[0]
    total, per = profile(LIBRARY, config)
    n = K.WARMUP
    print(f"{config}: compass step {total[1] / n:.1f} est. cycles (worst case), {total[0] / n:.1f} instructions")
    for name, (ins, hi) in sorted(per.items(), key=lambda kv: -kv[1][1]):
        print(f"  {name:32s} {hi / n:8.1f} est. cycles {ins / n:8.1f} instructions")
    return 0


if __name__ == "__main__":
    sys.exit(main())
