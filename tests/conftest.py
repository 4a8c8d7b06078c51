"""Shared fixtures: the default (thesis) design and the committed library, built once;
the small-target library (the same spec for an AVR without the on-device fits)."""
from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

from compassgen.paths import CACHE_ENV, DEFAULT_LIBRARY_DIR, cache_dir

# Under pytest-xdist (`make test` runs the suite on every core) each worker gets its own
# cache folder: the variant libraries and cffi builds in it are written without locks.
# A pytest run inside a test (the sanitized run) inherits the worker's folder as it is.
_WORKER = os.environ.get("PYTEST_XDIST_WORKER")
if _WORKER and cache_dir().parts[-2:] != ("xdist", _WORKER):
    os.environ[CACHE_ENV] = str(cache_dir("xdist", _WORKER))
from compassgen.pipeline import design_library, load_library, measure_errors, target_library
from compassgen.design.spec import load_spec

# A fixed profile: CI runs are reproducible and bounded in time; `--hypothesis-seed`
# or `--hypothesis-profile=thorough` explores further. `sanitized` is the ASan/UBSan
# rerun's (tests/sanitizers): it looks for memory errors on paths the full run has already
# checked for values (and for too much filtering), so fewer examples per property do.
settings.register_profile("ci", max_examples=150, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("sanitized", max_examples=40, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
settings.register_profile("thorough", max_examples=3000, deadline=None)
settings.load_profile("ci")


@pytest.fixture(scope="session")
def spec():
    return load_spec()


@pytest.fixture(scope="session")
def designs(spec):
    return design_library(spec)


@pytest.fixture(scope="session")
def library():
    """The committed libcompass/ (test_c_quality.py::test_generated_up_to_date proves it equals a fresh generation)."""
    return load_library(DEFAULT_LIBRARY_DIR)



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
