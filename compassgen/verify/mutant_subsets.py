"""Which collected tests are a kernel family's behavioural subset in a mutation run.

A test belongs to family K's subset when it is marked `@pytest.mark.kernel("K", ...)`, or
when it carries no kernel mark, runs the compiled library (requests the `library` fixture)
and names K: as its module (test_K.py, test_K_c.py) or as a parameter id (`[K]`,
`[K-chirp]`: the filter contract's parametrisation over the registry). A mark overrides the
module's name: a compass test in test_frame.py is the compass's. The same naming rule
decides whether a generated file is exercised at all (tests/test_coverage_map.py), so a new
kernel's tests join its subset without a list to update. The "generated == committed" check
(tests/test_c_quality.py) neither carries a mark nor names a kernel: it would kill every
mutant trivially."""
from __future__ import annotations

import re
from dataclasses import dataclass

_NODE = re.compile(r"^(?P<path>[^:]+)::[^\[]+(?:\[(?P<ids>.*)\])?$")


@dataclass(frozen=True)
class Collected:
    nodeid: str
    fixtures: tuple[str, ...]      # the fixtures it requests, transitively
    kernels: tuple[str, ...]       # the names of its kernel(...) marks


def names_family(nodeid: str, family: str) -> bool:
    """Whether the test's module or one of its parameter ids is the family's name."""
    match = _NODE.match(nodeid)
    if match is None:
        return False
    stem = match["path"].rsplit("/", 1)[-1].removesuffix(".py")
    return stem in (f"test_{family}", f"test_{family}_c") or family in (match["ids"] or "").split("-")


def in_subset(test: Collected, family: str) -> bool:
    if test.kernels:
        # a mark names the kernels a test is for; it overrides the module's name (a compass
        # test in test_frame.py needs the whole chain, not the frame kernel's library)
        return family in test.kernels
    return "library" in test.fixtures and names_family(test.nodeid, family)


def subset(collected: list[Collected], family: str) -> list[str]:
    """The node ids of family's behavioural tests, in collection order."""
    return [t.nodeid for t in collected if in_subset(t, family)]
