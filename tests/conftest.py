"""Shared fixtures: the default (thesis) design and the committed library, built once;
the small-target library (the same spec for an AVR without the on-device fits)."""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, settings

from compassgen.paths import DEFAULT_LIBRARY_DIR
from compassgen.pipeline import design_library, load_library, measure_errors, target_library
from compassgen.design.spec import load_spec

# A fixed profile: CI runs are reproducible and bounded in time; `--hypothesis-seed`
# or HYPOTHESIS_PROFILE=thorough explores further.
settings.register_profile("ci", max_examples=150, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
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
