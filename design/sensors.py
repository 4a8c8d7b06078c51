"""Sensor front pages: how common magnetometers and accelerometers deliver their samples,
so that firmware hands libcompass the int16 triples it expects, and the spec's axis lines
for a typical mount. docs/sensors.md is the page (its tables are checked against this
module by tests/design/test_sensors.py); `compassgen init --mag NAME --accel NAME` writes the
lines (design/spec_templates.py).

Typical mount: the chip flat on the board, top side up, its x axis pointing forward
(the body frame is x forward, y right, z down). Every part here has a right-handed frame
with z out of the top face, so the typical lines are body = (x, -y, -z) of the sensor:
["+x", "-y", "-z"]. The accelerometers report the specific force (+1 g on z when lying
flat, top up), which that map turns into the -1 g on body z libcompass expects.

`check` says which facts must be checked against the datasheet revision in hand (and by
the two-minute turn test of docs/sensors.md): where the package drawing of axis
directions was not at hand, or where revisions differ.
"""
from __future__ import annotations

from dataclasses import dataclass, field

Z_UP_MOUNT = ("+x", "-y", "-z")


@dataclass(frozen=True)
class Sensor:
    name: str                         # the `compassgen init` option value
    part: str
    kind: str                         # "mag" or "accel"
    interface: str
    registers: str                    # where the triple is and in which order
    byte_order: str
    unit: str                         # counts per `unit`
    ranges: dict                      # range label -> counts per unit
    default_range: str
    overflow: str
    axes: tuple[str, str, str] = Z_UP_MOUNT
    check: tuple[str, ...] = ()
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def counts_per_unit(self) -> float:
        return self.ranges[self.default_range]

    @property
    def counts_per_g(self) -> int:
        """Counts of 1 g at the default range (accelerometers)."""
        if self.kind != "accel":
            raise ValueError(f"{self.name} is no accelerometer")
        return int(round(self.ranges[self.default_range]))


SENSORS: dict[str, Sensor] = {s.name: s for s in (
    Sensor(
        name="hmc5883l", part="Honeywell HMC5883L", kind="mag", interface="I2C, address 0x1E",
        registers="0x03..0x08: X MSB, X LSB, Z MSB, Z LSB, Y MSB, Y LSB (X, Z, Y!)",
        byte_order="big-endian, two's complement", unit="gauss",
        ranges={"0.88 Ga": 1370, "1.3 Ga": 1090, "1.9 Ga": 820, "2.5 Ga": 660, "4.0 Ga": 440, "4.7 Ga": 390,
                "5.6 Ga": 330, "8.1 Ga": 230},
        default_range="1.3 Ga",
        overflow="-4096 (0xF000) in an axis that overflowed (valid data -2048..2047): drop the sample",
        check=("axis directions of the package drawing",),
        notes=("Configuration register B, bits GN2..GN0, selects the gain (default 1.3 Ga).",)),
    Sensor(
        name="qmc5883l", part="QST QMC5883L", kind="mag", interface="I2C, address 0x0D",
        registers="0x00..0x05: X LSB, X MSB, Y LSB, Y MSB, Z LSB, Z MSB; status 0x06",
        byte_order="little-endian, two's complement", unit="gauss",
        ranges={"2 G": 12000, "8 G": 3000}, default_range="8 G",
        overflow="status register 0x06 bit 1 (OVL) set when an axis is out of range: drop the sample",
        check=("axis directions of the package drawing", "the OVL behaviour (saturation value) of your revision"),
        notes=("Often sold as a 'HMC5883L' breakout (GY-271): a device at 0x0D is a QMC5883L.",
               "Control register 1 (0x09), bits RNG, selects 2 G or 8 G.")),
    Sensor(
        name="lis3mdl", part="ST LIS3MDL", kind="mag", interface="I2C, address 0x1C or 0x1E (SA1), or SPI",
        registers="OUT_X_L 0x28 .. OUT_Z_H 0x2D: X, Y, Z, low byte first; in I2C set bit 7 of the sub-address "
                  "(0xA8) to read all six in one transfer",
        byte_order="little-endian (CTRL_REG4 BLE = 0, the default), two's complement", unit="gauss",
        ranges={"4 gauss": 6842, "8 gauss": 3421, "12 gauss": 2281, "16 gauss": 1711}, default_range="4 gauss",
        overflow="no marker: values saturate at the ends of the int16 range; STATUS_REG ZYXOR is a data overrun "
                 "(a sample was missed), not an overflow",
        check=("the saturation behaviour at the range ends",),
        notes=("CTRL_REG2 bits FS1..FS0 select the range.",)),
    Sensor(
        name="mmc5983ma", part="MEMSIC MMC5983MA", kind="mag", interface="I2C, address 0x30, or SPI",
        registers="0x00..0x06: Xout0 (bits 17..10), Xout1 (9..2), Yout0, Yout1, Zout0, Zout1, XYZout2 "
                  "(bits 1..0 of X, Y, Z in bits 7..6, 5..4, 3..2)",
        byte_order="unsigned, offset binary (zero field = 32768 in 16 bits, 131072 in 18 bits)", unit="gauss",
        ranges={"8 G, 16 bits": 4096, "8 G, 18 bits": 16384}, default_range="8 G, 16 bits",
        overflow="no marker: the +-8 G range fills the 16-bit code (0 .. 65535); subtract 32768",
        check=("axis directions of the package drawing",),
        notes=("Its SET/RESET straps remove the bridge offset (issue 16's set/reset kernel).",
               "16 bits: drop XYZout2; 18 bits does not fit int16.")),
    Sensor(
        name="hmc102x_ad7795", part="Honeywell HMC1021 + HMC1022 bridges, AD7795 ADC (the thesis)", kind="mag",
        interface="SPI (AD7795), one conversion per axis (channels AIN1..AIN3)",
        registers="the AD7795 data register (0x03), 16 bits, MSB first, one read per channel",
        byte_order="offset binary in bipolar mode: code = 32768 (1 + AIN * gain / VREF); subtract 32768",
        unit="gauss",
        # 1.0 mV/V/gauss (typical; 0.8 .. 1.25 over parts) on a 5 V bridge, gain 64, VREF 2.5 V:
        # 32768 * 64 * 0.005 / 2.5 counts per gauss
        ranges={"gain 64, 5 V bridge, 2.5 V VREF": 4194.304},
        default_range="gain 64, 5 V bridge, 2.5 V VREF",
        overflow="codes 0x0000 and 0xFFFF are the ends of the range (the input is out of range)",
        axes=("+x", "+y", "+z"),
        check=("your board's bridge supply, reference and gain (the formula above)",
               "the sensitivity of your parts (0.8 .. 1.25 mV/V/gauss)"),
        notes=("The thesis mounts the bridges with their axes along the body axes: the identity map.",
               "Bridge offsets of about +-10 mV are larger than the Earth's field: calibrate, or use set/reset.")),
    Sensor(
        name="adxl345", part="Analog Devices ADXL345", kind="accel", interface="I2C, address 0x53 or 0x1D, or SPI",
        registers="DATAX0 0x32 .. DATAZ1 0x37: X, Y, Z, low byte first",
        byte_order="little-endian, two's complement, right-justified (DATA_FORMAT JUSTIFY = 0)", unit="g",
        ranges={"full resolution, any range": 256, "2 g, 10 bit": 256, "4 g, 10 bit": 128, "8 g, 10 bit": 64,
                "16 g, 10 bit": 32},
        default_range="full resolution, any range",
        overflow="no marker: values saturate at the range",
        notes=("DATA_FORMAT bit FULL_RES = 1 gives 3.9 mg per LSB at every range (the thesis's setting).",)),
    Sensor(
        name="mpu6050", part="InvenSense (TDK) MPU-6050", kind="accel", interface="I2C, address 0x68 or 0x69",
        registers="ACCEL_XOUT_H 0x3B .. ACCEL_ZOUT_L 0x40: X, Y, Z, high byte first",
        byte_order="big-endian, two's complement", unit="g",
        ranges={"2 g": 16384, "4 g": 8192, "8 g": 4096, "16 g": 2048}, default_range="4 g",
        overflow="no marker: values saturate at the range",
        notes=("ACCEL_CONFIG bits AFS_SEL select the range; at 4 g the scale is the examples' 8192 counts/g.",)),
)}


def sensor(name: str, kind: str) -> Sensor:
    s = SENSORS.get(name)
    if s is None or s.kind != kind:
        names = ", ".join(n for n, v in SENSORS.items() if v.kind == kind)
        raise ValueError(f"unknown {'magnetometer' if kind == 'mag' else 'accelerometer'} {name!r} (known: {names})")
    return s
