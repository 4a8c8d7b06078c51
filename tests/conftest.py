"""Shared fixtures: the default (thesis) design and the committed library, built once."""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, settings

from compassgen.paths import DEFAULT_LIBRARY_DIR
from compassgen.pipeline import design_library, load_library, measure_errors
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
