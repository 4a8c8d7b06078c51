"""Shared test helpers: C tool, tool and recording handling (ctools), edge signals and
Hypothesis strategies (signals), synthetic calibration data (calibration_synth),
CMSIS-DSP models (cmsis_reference), and the collection plugin of
tests/test_coverage_map.py (collection)."""
