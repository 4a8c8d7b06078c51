"""<prefix>_compass_step: the whole firmware chain in C equals the composition of the
kernels' bit-exact oracles, on synthetic data and on the RepoIMU recording."""
from __future__ import annotations

import dataclasses

import numpy as np

from compassgen.design.calibration.kernel import identity_params
from compassgen.kernels import FAMILIES
from compassgen.verify.repoimu import DATA_FILE, load_repoimu
from tests.helpers import ctools

# The chain's stages, then the heading's fields.
OUTPUTS = ("mag_filtered", "accel_filtered", "mag_corrected", "magnetic", "true_heading", "pitch", "roll", "status")


def check_with_model(designs, library, mag, acc, params=None):
    """The C chain against the registry's compass oracle (compassgen.kernels.compass_oracle:
    each filter's oracle in the chain's order, the calibration model, the heading oracle);
    (C outputs, oracle outputs)."""
    compass = library["compass"]
    compass.reset()
    got = compass.process(mag, acc, params)
    want = FAMILIES["compass"].oracle(designs, mag, acc, params or identity_params())
    for output in OUTPUTS:
        assert np.array_equal(got[output].astype(np.int64), np.asarray(want[output], dtype=np.int64)), output
    return got, want


def check(designs, library, mag, acc, params=None):
    """check_with_model's C outputs."""
    return check_with_model(designs, library, mag, acc, params)[0]


def noisy_turn(n=400, seed=3):
    rng = np.random.default_rng(seed)
    psi = np.linspace(0, 4 * np.pi, n)
    mag = np.stack([6000 * np.cos(psi), -6000 * np.sin(psi), np.full(n, 9000.0)], axis=1)
    acc = np.tile([200.0, -150.0, 8192.0], (n, 1))
    mag += rng.normal(0, 60, mag.shape)
    acc += rng.normal(0, 40, acc.shape)
    spikes = rng.choice(n, 8, replace=False)
    mag[spikes, 0] += 12000
    return np.round(mag).astype(np.int16), np.round(acc).astype(np.int16)


def test_chain_equals_composed_oracles_identity_calibration(designs, library):
    mag, acc = noisy_turn()
    got = check(designs, library, mag, acc)
    assert np.all(got["status"] == 0)


def test_chain_equals_composed_oracles_with_a_calibration(designs, library):
    mag, acc = noisy_turn(seed=4)
    params = dataclasses.replace(identity_params(), offset=(150 * 256, -80 * 256, 40 * 256),
                                 matrix=(17000, 300, 0, 300, 15800, 0, 0, 0, 16384))
    check(designs, library, mag, acc, params)


def test_zero_vectors_give_a_status_not_a_crash(designs, library):
    zeros = np.zeros((30, 3), dtype=np.int16)
    got = check(designs, library, zeros, zeros)
    assert np.all(got["status"] != 0)


def test_extreme_inputs(designs, library):
    rng = np.random.default_rng(9)
    mag = rng.choice([-32768, 32767, 0, 1, -1], size=(200, 3)).astype(np.int16)
    acc = rng.choice([-32768, 32767, 0, 1, -1], size=(200, 3)).astype(np.int16)
    check(designs, library, mag, acc)


def test_repoimu_recording_through_the_whole_chain(designs, library):
    """The real roll recording (RepoIMU TStick via `ahrs`, MIT), scaled as compassgen/verify/repoimu.py documents."""
    data = load_repoimu(ctools.require_data(DATA_FILE))
    got = check(designs, library, data["mag"][:3000].astype(np.int16), data["acc"][:3000].astype(np.int16))
    assert np.mean(got["status"] == 0) > 0.95
