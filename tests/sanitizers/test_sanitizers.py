"""The C-facing tests again, against a build with AddressSanitizer and
UndefinedBehaviorSanitizer (every finding fatal): any out-of-bounds access, signed
overflow, invalid shift or misaligned access in the generated C fails this test."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from compassgen.verify.sanitizer_run import asan_runtime, sanitized_env
from tests.helpers import ctools

REPO = ctools.REPO
# The suites that drive the generated C through cffi (the sanitized run skips itself),
# relative to tests/.
C_SUITES = ["bindings/test_filter_contract.py", "design/test_fir.py", "design/test_iir.py",
            "design/test_smoothing.py", "design/test_atan2.py", "design/test_heading.py",
            "design/calibration/test_calibration_c.py", "design/test_compass.py", "design/test_compass_status.py",
            "design/test_disturbance.py", "design/test_wmm_table.py", "design/calibration/test_calibration3d_c.py",
            "calibrate/test_calibration_scaling.py",
            "codegen/test_variants.py::test_variant_matches_oracles"]


# what the sanitized run leaves out (see below)
SANITIZED_K = "not plot and not geometric and not test_no_false_alarm_on_the_clean_parts_of_the_recordings"


def require_asan_runtime() -> str:
    ctools.require_tool("gcc")
    path = asan_runtime()
    if path is None:
        ctools.missing("libasan.so not found (install gcc's libasan)")
    return path


@pytest.mark.skipif(os.environ.get("COMPASSGEN_SANITIZE"), reason="already inside the sanitized run")
def test_c_suites_pass_under_asan_and_ubsan():
    missing = [s for s in C_SUITES if not (REPO / "tests" / s.split("::")[0]).is_file()]
    assert not missing, f"C_SUITES names test files that do not exist: {missing}"
    env = dict(os.environ, **sanitized_env(require_asan_runtime()))
    # Plotting tests are left out: matplotlib's own C extensions abort under a
    # preloaded ASan runtime, and they exercise no generated C. So does casadi (the
    # recordings' sphere fit, the comparison with the geometric fit); the C they feed
    # runs sanitized in the other tests.
    # The sanitized profile (tests/conftest.py); SANITIZE_PROFILE=ci reruns every example.
    profile = os.environ.get("SANITIZE_PROFILE", "sanitized")
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", "-k", SANITIZED_K,
                           f"--hypothesis-profile={profile}",
                           *[f"tests/{s}" for s in C_SUITES]],
                          cwd=REPO, env=env, capture_output=True, text=True, timeout=1200)
    tail = (proc.stdout + proc.stderr)[-4000:]
    assert proc.returncode == 0, tail
    assert " passed" in proc.stdout and "error" not in proc.stdout.lower().split("passed")[-1], tail
