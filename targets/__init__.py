"""The target matrix (issue 15): the generated library built for 8-, 16- and 32-bit
microcontrollers and run under emulation, bit-exact with the host.

- platforms.py: the targets (compiler, flags, int width, emulator, board memory);
- probe.py: the probe program, generated from a library's manifest.json (one driver per
  kernel kind; filters need none);
- matrix.py: build the probe for a target, run it, read its output;
- footprint.py: text/rodata/data/bss and worst stack of every kernel per target, and the
  helper/libc calls each needs;
- run.py: `python -m targets.run` writes targets/results.json, targets/footprint.md and
  the README's tables.

docs/portability.md describes the matrix, its findings and how to port."""
