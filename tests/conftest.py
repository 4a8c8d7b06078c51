"""Shared fixtures: the default (thesis) design and the committed library, built once;
the small-target library (the same spec for an AVR without the on-device fits).

The library under test is the committed libcompass/, or the one $COMPASSGEN_TEST_LIBRARY
names (`compassgen mutants` points it at each mutant; docs/mutation.md)."""
from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, Verbosity, settings

from compassgen.paths import CACHE_ENV, DEFAULT_LIBRARY_DIR, cache_dir

# Under pytest-xdist (`make test` runs the suite on every core) each worker gets its own
# cache folder: the variant libraries and cffi builds in it are written without locks.
# A pytest run inside a test (the sanitized run) inherits the worker's folder as it is.
_WORKER = os.environ.get("PYTEST_XDIST_WORKER")
if _WORKER and cache_dir().parts[-2:] != ("xdist", _WORKER):
    os.environ[CACHE_ENV] = str(cache_dir("xdist", _WORKER))
from compassgen.pipeline import load_library, measure_errors, target_library
from compassgen.design.spec import load_spec
from compassgen.verify.mutant_library import LIBRARY_ENV
from tests.helpers.designed import designed

# A fixed profile: CI runs are reproducible and bounded in time; `--hypothesis-seed`
# or `--hypothesis-profile=thorough` explores further. `sanitized` is the ASan/UBSan
# rerun's (tests/sanitizers): it looks for memory errors on paths the full run has already
# checked for values (and for too much filtering), so fewer examples per property do.
settings.register_profile("ci", max_examples=150, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("sanitized", max_examples=40, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
settings.register_profile("thorough", max_examples=3000, deadline=None)
# The mutation run: the same examples as "ci", no shrinking (a failure is all it needs)
# and no example database (a mutant's failures must not replay in later runs).
settings.register_profile("mutants", parent=settings.get_profile("ci"), database=None, verbosity=Verbosity.quiet,
                          phases=(Phase.explicit, Phase.reuse, Phase.generate))
settings.load_profile("ci")


@pytest.fixture(scope="session")
def spec():
    return load_spec()


def pytest_configure(config):
    config.addinivalue_line("markers", "kernel(*names): a behavioural test of these kernels' generated C "
                                       "(joins their subset in `compassgen mutants`; compassgen/verify/mutant_subsets.py)")


@pytest.fixture(scope="session")
def designs(spec):
    return designed(spec)


@pytest.fixture(scope="session")
def library_dir() -> Path:
    """The library under test: the committed libcompass/ (test_c_quality.py::test_generated_up_to_date
    proves it equals a fresh generation), or $COMPASSGEN_TEST_LIBRARY."""
    return Path(os.environ.get(LIBRARY_ENV) or DEFAULT_LIBRARY_DIR)


@pytest.fixture(scope="session")
def library(library_dir):
    return load_library(library_dir)



@pytest.fixture(scope="session")
def measured(designs, library):
    """The C against the float designs on the test and worst-case signals (verify.measure)."""
    return measure_errors(designs, library)


# [target] of the small-target library: every choice differs from the committed (Cortex-M3)
# library's: the bit-by-bit square root, GNU99 build files, no <prefix>_cal_fit.c.
SMALL_TARGET = {"core": "avr", "on_device_fit": False}


@pytest.fixture(scope="session")
def small_library():
    """(LibraryDesign, directory) of the small-target library, generated in the cache folder."""
    return target_library("small", SMALL_TARGET)
