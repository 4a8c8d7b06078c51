"""numpy in, numpy out: each kernel of a built libcompass as a small Python object.

One C call per array (the block `process` function), never a Python loop per sample.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping

import numpy as np

from .build import build


class Filter:
    """A filter kernel with its own C state; `process` continues from the last call."""

    def __init__(self, module, name: str, entry: dict):
        self._ffi, self._lib = module.ffi, module.lib
        self.name = name
        self.manifest = entry
        base = entry["c"]["init"].split("(")[0].split()[-1][: -len("_init")]
        self._init = getattr(self._lib, f"{base}_init")
        self._step = getattr(self._lib, f"{base}_step")
        self._process = getattr(self._lib, f"{base}_process")
        self._state = self._ffi.new(f"{entry['c']['state_type']} *")
        self.reset()

    @property
    def state_bytes(self) -> int:
        return self._ffi.sizeof(self._state[0])

    def reset(self) -> None:
        self._init(self._state)

    def step(self, x: int) -> int:
        return int(self._step(self._state, _int16_scalar(x)))

    def process(self, x) -> np.ndarray:
        samples = _int16_array(x)
        out = np.empty_like(samples)
        if len(samples):
            self._process(self._state, self._ffi.from_buffer("int16_t[]", samples),
                          self._ffi.from_buffer("int16_t[]", out), len(samples))
        return out


class Library:
    """All kernels of one generated library, by manifest name (`lib.fir`, `lib["iir"]`).

    `wrappers` maps a manifest kernel name to its wrapper class (the kernel registry's
    `binding`, see compassgen.pipeline.load_library); kernels without one are reached
    through the raw cffi module (`lib.ffi`, `lib.lib`)."""

    def __init__(self, library_dir: Path, wrappers: Mapping[str, type], **build_options):
        self.directory = Path(library_dir)
        self.manifest = json.loads((self.directory / "manifest.json").read_text())
        self.module = build(self.directory, **build_options)
        self.ffi, self.lib = self.module.ffi, self.module.lib
        self.kernels = {name: wrappers[name](self.module, name, entry)
                        for name, entry in self.manifest["kernels"].items() if name in wrappers}

    @property
    def filters(self) -> dict:
        """The stateful one-channel filters (init / step / process), by name."""
        return {name: k for name, k in self.kernels.items() if isinstance(k, Filter)}

    def __getitem__(self, name: str):
        return self.kernels[name]

    def __getattr__(self, name: str):
        members = self.__dict__.get("kernels", {})
        if name in members:
            return members[name]
        raise AttributeError(name)


def c_function_name(signature: str) -> str:
    """The function name of a C declaration such as 'uint16_t lc_atan2(int16_t y, ...)'."""
    return signature.split("(")[0].split()[-1]


class Atan2:
    """<prefix>_atan2 / _atan2_32: binary angles (uint16, 65536 = 360 deg) of (x, y) pairs."""

    def __init__(self, module, name: str, entry: dict):
        self._ffi, self._lib = module.ffi, module.lib
        self.name = name
        self.manifest = entry
        self._atan2 = getattr(self._lib, c_function_name(entry["c"]["atan2"]))
        self._atan2_32 = getattr(self._lib, c_function_name(entry["c"]["atan2_32"]))
        self._process = getattr(self._lib, c_function_name(entry["c"]["process"]))

    def __call__(self, y: int, x: int) -> int:
        return int(self._atan2(_int16_scalar(y), _int16_scalar(x)))

    def atan2_32(self, y: int, x: int) -> int:
        return int(self._atan2_32(_int32_scalar(y), _int32_scalar(x)))

    def process(self, y, x) -> np.ndarray:
        """Element-wise over two equal-length 1-D int16 arrays, one C call."""
        ys, xs = _int16_array(y), _int16_array(x)
        if ys.shape != xs.shape:
            raise ValueError(f"y and x differ in length: {ys.shape} vs {xs.shape}")
        out = np.empty(ys.shape, dtype=np.uint16)
        if len(ys):
            self._process(self._ffi.from_buffer("int16_t[]", ys), self._ffi.from_buffer("int16_t[]", xs),
                          self._ffi.from_buffer("uint16_t[]", out), len(ys))
        return out


class Heading:
    """<prefix>_heading over (N, 3) int16 magnetometer and accelerometer arrays.

    `process` returns a dict of numpy arrays: magnetic, true_heading (uint16 binary angles),
    pitch, roll (int16 binary angles) and status (uint8), one C call for all N samples."""

    FIELDS = ("magnetic", "true_heading", "pitch", "roll", "status")

    def __init__(self, module, name: str, entry: dict):
        self._ffi, self._lib = module.ffi, module.lib
        self.name = name
        self.manifest = entry
        self.result_type = entry["c"]["result_type"]
        self._heading = getattr(self._lib, c_function_name(entry["c"]["heading"]))
        self._process = getattr(self._lib, c_function_name(entry["c"]["process"]))
        self._set_declination = getattr(self._lib, c_function_name(entry["c"]["set_declination"]))
        self._get_declination = getattr(self._lib, c_function_name(entry["c"]["get_declination"]))
        self.status = {code: getattr(self._lib, item["macro"]) for code, item in entry["c"]["status"].items()}
        ffi, t = self._ffi, self.result_type
        self._dtype = np.dtype({
            "names": list(self.FIELDS),
            "formats": [np.uint16, np.uint16, np.int16, np.int16, np.uint8],
            "offsets": [ffi.offsetof(t, f) for f in self.FIELDS],
            "itemsize": ffi.sizeof(t),
        })

    @property
    def declination(self) -> int:
        """The declination true_heading adds (int16 binary angle): the spec's until set."""
        return int(self._get_declination())

    @declination.setter
    def declination(self, value: int) -> None:
        self._set_declination(_int16_scalar(value))

    def __call__(self, mag, acc) -> dict:
        """One sample: mag, acc are 3 ints each; returns a dict of Python ints."""
        out = self.process(np.asarray(mag).reshape(1, 3), np.asarray(acc).reshape(1, 3))
        return {k: int(v[0]) for k, v in out.items()}

    def process(self, mag, acc) -> dict:
        m, a = _vector_pair(mag, acc)
        n = len(m)
        results = self._ffi.new(f"{self.result_type}[]", max(n, 1))
        if n:
            self._process(self._ffi.from_buffer("int16_t[]", m), self._ffi.from_buffer("int16_t[]", a),
                          results, n)
        raw = np.frombuffer(self._ffi.buffer(results), dtype=self._dtype, count=n)
        return {f: np.array(raw[f]) for f in self.FIELDS}


class Compass:
    """<prefix>_compass_process over (N, 3) raw magnetometer and accelerometer arrays:
    the whole filter -> calibration -> tilt -> heading (-> disturbance) chain, one C call
    for N sample sets. The states persist across calls (`reset` clears them, and makes the
    accelerometer calibration and the alignment the identity). `cal` is a
    design.calibration.kernel.CalParams (None: the identity, as when never calibrated);
    `set_accel_cal` / `set_alignment` install the other two (sealed) and return the C's
    status (0: installed). The result has the output struct's fields by name: the vectors,
    the heading fields, `step_status` (the status word), and `disturbance_<field>` when
    the library has the disturbance detector."""

    VECTORS = ("mag_filtered", "mag_corrected", "accel_filtered", "accel_corrected")

    def __init__(self, module, name: str, entry: dict):
        self._ffi, self._lib = module.ffi, module.lib
        self.name = name
        self.manifest = entry
        base = c_function_name(entry["c"]["init"]).removesuffix("_init")
        self.prefix = base.removesuffix("_compass")
        self._init = getattr(self._lib, f"{base}_init")
        self._process = getattr(self._lib, f"{base}_process")
        self._set_reference = getattr(self._lib, f"{base}_set_reference", None)
        self._learn_reference = getattr(self._lib, f"{base}_learn_reference", None)
        self.status_bits = {k: getattr(self._lib, item["macro"]) for k, item in entry["c"]["status"].items()}
        self.settle_samples = int(getattr(self._lib, f"{base.upper()}_SETTLE_SAMPLES"))
        # steps between evaluations after the first block: learn_reference and the hold count those
        self.period = int(getattr(self._lib, f"{base.upper()}_PERIOD"))
        self.output_type = f"{base}_output_t"
        self._state = self._ffi.new(f"{base}_state_t *")
        self.reset()

    def reset(self) -> None:
        self._init(self._state)

    def set_reference(self, field: int, gravity: int, inclination: int) -> None:
        """<prefix>_compass_set_reference: the disturbance check's reference."""
        self._set_reference(self._state, _uint16_scalar(field), _uint16_scalar(gravity), _int16_scalar(inclination))

    def learn_reference(self, samples: int) -> None:
        self._learn_reference(self._state, _uint16_scalar(samples))

    def cal_struct(self, params=None, checksum: int | None = None):
        """A C lc_cal_params_t holding `params`: sealed with its checksum, or carrying
        `checksum` as given (e.g. a wrong one)."""
        if params is None:
            cal = self._ffi.new(f"{self.prefix}_cal_params_t *")
            getattr(self._lib, f"{self.prefix}_cal_params_identity")(cal)
            return cal
        cal = cal_params_struct(self._ffi, params, checksum=checksum if checksum is not None else 0,
                                prefix=self.prefix)
        if checksum is None:
            getattr(self._lib, f"{self.prefix}_cal_params_seal")(cal)  # any object with the fields will do
        return cal

    def set_accel_cal(self, params, checksum: int | None = None) -> int:
        """Install an accelerometer calibration (sealed unless `checksum` is given)."""
        setter = getattr(self._lib, f"{self.prefix}_compass_set_accel_cal")
        return int(setter(self._state, self.cal_struct(params, checksum)))

    def set_alignment(self, params, checksum: int | None = None) -> int:
        """Install a mounting alignment (sealed unless `checksum` is given)."""
        setter = getattr(self._lib, f"{self.prefix}_compass_set_alignment")
        return int(setter(self._state, self.cal_struct(params, checksum)))

    @property
    def state(self):
        """The C state (cffi), e.g. to corrupt it in a test."""
        return self._state

    def process(self, mag, acc, cal=None, checksum: int | None = None) -> dict:
        m, a = _vector_pair(mag, acc)
        n = len(m)
        out = self._ffi.new(f"{self.output_type}[]", max(n, 1))
        if n:
            self._process(self._state, self.cal_struct(cal, checksum), self._ffi.from_buffer("int16_t[]", m),
                          self._ffi.from_buffer("int16_t[]", a), out, n)
        raw = np.frombuffer(self._ffi.buffer(out), dtype=self._dtype(), count=n)
        return {name: np.array(raw[name]) for name in raw.dtype.names}

    def _dtype(self) -> np.dtype:
        """The output struct as a numpy structured dtype (offsets from the compiler)."""
        ffi, t = self._ffi, self.output_type
        heading_t = f"{self.prefix}_heading_t"
        base = ffi.offsetof(t, "heading")
        names = list(self.VECTORS) + list(Heading.FIELDS) + ["step_status"]
        formats = [(np.int16, 3)] * len(self.VECTORS) + [np.uint16, np.uint16, np.int16, np.int16, np.uint8, np.uint16]
        offsets = ([ffi.offsetof(t, v) for v in self.VECTORS]
                   + [base + ffi.offsetof(heading_t, f) for f in Heading.FIELDS] + [ffi.offsetof(t, "status")])
        if self._set_reference is not None:
            inner = ffi.offsetof(t, "disturbance")
            disturbance_t = f"{self.prefix}_disturbance_t"
            names += [f"disturbance_{f}" for f in Disturbance.FIELDS]
            formats += list(Disturbance.FORMATS)
            offsets += [inner + ffi.offsetof(disturbance_t, f) for f in Disturbance.FIELDS]
        return np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": ffi.sizeof(t)})


class Disturbance:
    """<prefix>_disturbance over (N, 3) int16 magnetometer and accelerometer arrays, with its
    own C state (`process` continues from the last call): a dict of numpy arrays (field,
    gravity, inclination, field_deviation, inclination_deviation, flags)."""

    FIELDS = ("field", "gravity", "inclination", "field_deviation", "inclination_deviation", "flags")
    FORMATS = (np.uint16, np.uint16, np.int16, np.int32, np.int32, np.uint8)

    def __init__(self, module, name: str, entry: dict):
        self._ffi, self._lib = module.ffi, module.lib
        self.name = name
        self.manifest = entry
        c = entry["c"]
        self.result_type = c["result_type"]
        self._init, self._set_reference, self._learn, self._process = (
            getattr(self._lib, c_function_name(c[key])) for key in ("init", "set_reference", "learn", "process"))
        self.flags = {k: getattr(self._lib, item["macro"]) for k, item in c["flags"].items()}
        self._state = self._ffi.new(f"{c['state_type']} *")
        ffi, t = self._ffi, self.result_type
        self._dtype = np.dtype({"names": list(self.FIELDS), "formats": list(self.FORMATS),
                                "offsets": [ffi.offsetof(t, f) for f in self.FIELDS], "itemsize": ffi.sizeof(t)})
        self.reset()

    def reset(self) -> None:
        self._init(self._state)

    def set_reference(self, field: int, gravity: int, inclination: int) -> None:
        self._set_reference(self._state, _uint16_scalar(field), _uint16_scalar(gravity), _int16_scalar(inclination))

    def learn(self, samples: int) -> None:
        self._learn(self._state, _uint16_scalar(samples))

    def process(self, mag, acc) -> dict:
        m, a = _vector_pair(mag, acc)
        n = len(m)
        results = self._ffi.new(f"{self.result_type}[]", max(n, 1))
        if n:
            self._process(self._state, self._ffi.from_buffer("int16_t[]", m), self._ffi.from_buffer("int16_t[]", a),
                          results, n)
        raw = np.frombuffer(self._ffi.buffer(results), dtype=self._dtype, count=n)
        return {f: np.array(raw[f]) for f in self.FIELDS}


class WmmTable:
    """<prefix>_wmm_table_lookup over arrays of positions (degrees * 1e7, int32): a dict of
    numpy arrays (declination, inclination as int16 binary angles, field_nt, error_cdeg,
    status), one C call for all of them."""

    FIELDS = ("declination", "inclination", "field_nt", "error_cdeg", "status")
    FORMATS = (np.int16, np.int16, np.uint32, np.uint16, np.uint8)

    def __init__(self, module, name: str, entry: dict):
        self._ffi, self._lib = module.ffi, module.lib
        self.name = name
        self.manifest = entry
        self.result_type = entry["c"]["result_type"]
        self._process = getattr(self._lib, c_function_name(entry["c"]["process"]))
        ffi, t = self._ffi, self.result_type
        self._dtype = np.dtype({"names": list(self.FIELDS), "formats": list(self.FORMATS),
                                "offsets": [ffi.offsetof(t, f) for f in self.FIELDS], "itemsize": ffi.sizeof(t)})

    def __call__(self, latitude_e7: int, longitude_e7: int) -> dict:
        out = self.lookup(np.array([latitude_e7]), np.array([longitude_e7]))
        return {k: int(v[0]) for k, v in out.items()}

    def lookup(self, latitude_e7, longitude_e7) -> dict:
        lat = np.ascontiguousarray(latitude_e7, dtype=np.int64)
        lon = np.ascontiguousarray(longitude_e7, dtype=np.int64)
        if lat.shape != lon.shape or lat.ndim != 1:
            raise ValueError(f"expected two 1-D arrays of one length, got {lat.shape} and {lon.shape}")
        if lat.size and (min(lat.min(), lon.min()) < -(2**31) or max(lat.max(), lon.max()) >= 2**31):
            raise ValueError("positions outside the int32 range")
        lat32, lon32 = lat.astype(np.int32), lon.astype(np.int32)
        n = len(lat32)
        results = self._ffi.new(f"{self.result_type}[]", max(n, 1))
        if n:
            self._process(self._ffi.from_buffer("int32_t[]", lat32), self._ffi.from_buffer("int32_t[]", lon32),
                          results, n)
        raw = np.frombuffer(self._ffi.buffer(results), dtype=self._dtype, count=n)
        return {f: np.array(raw[f]) for f in self.FIELDS}


class SetReset:
    """<prefix>_setreset: split set/reset pairs, a running offset estimate (its own C state;
    `reset` clears it) and the correction of samples read between pulses."""

    def __init__(self, module, name: str, entry: dict):
        self._ffi, self._lib = module.ffi, module.lib
        self.name = name
        self.manifest = entry
        c = entry["c"]
        self._split, self._init = getattr(self._lib, c_function_name(c["split"])), getattr(self._lib, c_function_name(c["init"]))
        self._update, self._offset = getattr(self._lib, c_function_name(c["update"])), getattr(self._lib, c_function_name(c["offset"]))
        self._correct = getattr(self._lib, c_function_name(c["correct"]))
        self.state = self._ffi.new(f"{c['state_type']} *")
        self.reset()

    def reset(self) -> None:
        self._init(self.state)

    def _triple(self, v):
        return self._ffi.new("int16_t[3]", [_int16_scalar(x) for x in np.asarray(v).reshape(3)])

    def split(self, set_reading, reset_reading) -> tuple[np.ndarray, np.ndarray]:
        field, offset = self._ffi.new("int16_t[3]"), self._ffi.new("int16_t[3]")
        self._split(self._triple(set_reading), self._triple(reset_reading), field, offset)
        return np.array(list(field), np.int16), np.array(list(offset), np.int16)

    def update(self, set_reading, reset_reading) -> np.ndarray:
        field = self._ffi.new("int16_t[3]")
        self._update(self.state, self._triple(set_reading), self._triple(reset_reading), field)
        return np.array(list(field), np.int16)

    def offset(self) -> np.ndarray:
        out = self._ffi.new("int16_t[3]")
        self._offset(self.state, out)
        return np.array(list(out), np.int16)

    def correct(self, raw, polarity: int) -> np.ndarray:
        """(N, 3) samples read with `polarity` (bit 0: 0 set, 1 reset), one C call a sample."""
        vectors = _int16_vectors(np.atleast_2d(raw))
        out = np.empty_like(vectors)
        field = self._ffi.new("int16_t[3]")
        for i, v in enumerate(vectors):
            self._correct(self.state, self._triple(v), int(polarity) & 0xFF, field)
            out[i] = list(field)
        return out


def cal_params_struct(ffi, params, checksum: int | None = None, prefix: str = "lc"):
    """A C <prefix>_cal_params_t holding a design.calibration.kernel.CalParams; the checksum
    is the Python CRC-32 of the fields (equal to <prefix>_cal_params_seal's) unless given."""
    cal = ffi.new(f"{prefix}_cal_params_t *")
    cal.version, cal.shift, cal.method, cal.reserved = params.version, params.shift, params.method, params.reserved
    for i, v in enumerate(params.offset):
        cal.offset[i] = v
    for i, v in enumerate(params.matrix):
        cal.matrix[i] = v
    cal.checksum = params.checksum if checksum is None else checksum
    return cal



def _int16_vectors(v) -> np.ndarray:
    """(N, 3) int16, C-contiguous (x, y, z interleaved); out-of-range values are an error."""
    arr = np.asarray(v)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"expected an (N, 3) array of vectors, got shape {arr.shape}")
    return _int16_checked(arr, "sensor values")


def _vector_pair(mag, acc) -> tuple[np.ndarray, np.ndarray]:
    """Magnetometer and accelerometer (N, 3) arrays of the same N."""
    m, a = _int16_vectors(mag), _int16_vectors(acc)
    if m.shape != a.shape:
        raise ValueError(f"mag and acc differ in shape: {m.shape} vs {a.shape}")
    return m, a


def _int32_scalar(x) -> int:
    value = int(x)
    if not -(2**31) <= value < 2**31:
        raise ValueError(f"value {value} outside the int32 range")
    return value


def _int16_array(x) -> np.ndarray:
    """A C-contiguous int16 copy; values outside int16 are an error, not a silent wrap."""
    arr = np.asarray(x)
    if arr.ndim != 1:
        raise ValueError(f"expected a 1-D array of samples, got shape {arr.shape}")
    return _int16_checked(arr, "samples")


def _int16_checked(arr: np.ndarray, what: str) -> np.ndarray:
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"{what} must be integers (int16), got dtype {arr.dtype}")
    if arr.size and (arr.min() < -32768 or arr.max() > 32767):
        raise ValueError(f"{what} outside the int16 range [-32768, 32767]")
    return np.ascontiguousarray(arr, dtype=np.int16)


def _uint16_scalar(x) -> int:
    value = int(x)
    if not 0 <= value <= 65535:
        raise ValueError(f"value {value} outside the uint16 range [0, 65535]")
    return value


def _int16_scalar(x) -> int:
    value = int(x)
    if not -32768 <= value <= 32767:
        raise ValueError(f"sample {value} outside the int16 range [-32768, 32767]")
    return value
