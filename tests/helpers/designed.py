"""The designs of a spec, computed once per process.

A plain module (conftest.py is imported afresh by every pytest session in a process, this
one is not): `compassgen mutants` runs a test subset once in its parent process and then
once per mutant in forked children, which inherit the designs instead of redoing them."""
from __future__ import annotations

import functools

from compassgen.pipeline import design_library


@functools.lru_cache(maxsize=None)
def designed(spec):
    return design_library(spec)
