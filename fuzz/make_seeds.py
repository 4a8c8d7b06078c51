"""Write the small committed seed corpus of fuzz/corpus/<family>/ (deterministic)."""
from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

CORPUS = Path(__file__).resolve().parent / "corpus"


def i16(values) -> bytes:
    return np.asarray(values, dtype="<i2").tobytes()


def params(version=1, shift=0, method=0, offset=(0, 0, 0), matrix=(32767, 0, 0, 0, 32767, 0, 0, 0, 32767)) -> bytes:
    body = struct.pack("<HBB3i9hH", version, shift, method, *offset, *matrix, 0)
    return body + struct.pack("<I", zlib.crc32(body))


def seeds() -> dict[str, dict[str, bytes]]:
    t = np.arange(64)
    sine = np.round(30000 * np.sin(t / 5)).astype(int)
    zero_state = bytes(84)
    filters = {f"k{k}_sine": bytes([k]) + zero_state + i16(sine) for k in range(8)}
    filters["k3_extremes"] = bytes([3]) + zero_state + i16([32767, -32768] * 16)
    atan2 = {"edges": i16([0, 0, 0, 1, 1, 0, 0, -1, -1, 0, -32768, -32768, 32767, -32768, -32768, 32767, 12345, 12346]),
             "sine": i16(np.ravel(np.c_[sine, np.round(30000 * np.cos(t / 5)).astype(int)]))}
    heading = {"level": i16([20000, 0, 15000, 0, 0, -16384, 0, 20000, 15000, 0, 0, -16384]),
               "edges": i16([0, 0, 0, 0, 0, -1, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, -1, 1, 0, 0, -1, 0, 0])}
    ring = np.c_[np.round(3000 * np.cos(t / 10)) + 100, np.round(1500 * np.sin(t / 10)) - 50, np.zeros(64)]
    tail = bytes(6) + struct.pack("<H", 8192) + b"\x00"
    cal = {"identity_ring": params() + tail + i16(np.ravel(ring)),
           "shifted": params(shift=3, method=2, offset=(256, -512, 1 << 23)) + tail + i16(np.ravel(ring[:20]))}
    walk = np.ravel(np.c_[np.round(20000 * np.cos(t / 8)), np.round(20000 * np.sin(t / 8)), np.full(64, 15000),
                          np.zeros(64), np.zeros(64), np.full(64, -16384)])
    # an accelerometer calibration (256 -> 8192 counts/g, shift 6) and a 3-degree alignment (Q14)
    accel = params(shift=6, method=5, offset=(256 * 4, -256 * 3, 256 * 10),
                   matrix=(16384, 60, -40, 60, 16200, 20, -40, 20, 16500))
    c, s = round(16384 * np.cos(np.radians(3))), round(16384 * np.sin(np.radians(3)))
    alignment = params(shift=1, method=7, matrix=(c, 0, s, 0, 16384, 0, -s, 0, c))
    compass = {"identity_turn": b"\x00" + i16(walk[:12 * 24]),
               "sealed_turn": b"\x01" + params(shift=1)[:40] + i16(walk[:12 * 24]),
               "front_end_turn": b"\x07" + params(shift=1)[:40] + accel[:40] + alignment[:40] + i16(walk[:12 * 24])}
    frame = {"rotation": bytes([0x04, 20, 30, 251]), "accel": bytes([0x09, 10, 246, 3, 5, 250, 2, 1, 255, 4]),
             "alignment_image": bytes([0x12]) + alignment[:40] + i16([100, -200, 300]),
             "accel_image": bytes([0x11]) + accel[:40]}
    ramp = np.arange(16)
    pairs = [bytes([0]) + i16([5000 + 3 * k, -2000, 7000]) + i16([-3000 + 3 * k, 2500, -500]) for k in ramp]
    samples = [bytes([3]) + i16([4000, -1000, 3000, 0, 0, 0]) for _ in range(4)]
    setreset = {"pairs_and_samples": b"\x00" + b"".join(pairs + samples),
                "corrupted_state": b"\x01" + np.asarray([2**30, -2**31, 7, 3], dtype="<i4").tobytes()
                + b"".join(samples + pairs[:3])}
    # a level turn at |B| = 8192 (the default reference), then a magnet: |B| up by 10 %
    calm = np.ravel(np.c_[np.round(5000 * np.cos(t / 8)), np.round(5000 * np.sin(t / 8)), np.full(64, 6488),
                          np.zeros(64), np.zeros(64), np.full(64, -8192)])
    stepped = np.ravel(np.c_[np.round(5500 * np.cos(t / 8)), np.round(5500 * np.sin(t / 8)), np.full(64, 7137),
                             np.zeros(64), np.zeros(64), np.full(64, -8192)])
    reference = struct.pack("<HHhH", 8192, 8192, 6000, 0)
    disturbance = {"turn_then_magnet": b"\x01" + reference + i16(np.r_[calm, stepped]),
                   "learn": b"\x02" + struct.pack("<HHhH", 0, 0, 0, 16) + i16(calm)}
    positions = np.array([[0, 0], [306700000, 1040600000], [-337000000, 1512000000], [-600000000, 1800000000],
                          [750000000, -1800000000], [900000000, 0], [-900000000, 0], [2**31 - 1, -2**31]])
    wmm_table = {"cities_and_edges": positions.astype("<i4").tobytes()}
    return {"filters": filters, "atan2": atan2, "heading": heading, "cal": cal, "compass": compass, "frame": frame,
            "setreset": setreset, "disturbance": disturbance, "wmm_table": wmm_table}


def main() -> int:
    for family, files in seeds().items():
        d = CORPUS / family
        d.mkdir(parents=True, exist_ok=True)
        for name, data in files.items():
            (d / f"seed_{name}").write_bytes(data)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
