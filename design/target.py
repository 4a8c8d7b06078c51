"""The microcontroller a library is generated for (the spec's [target]): what each core
family has, and the implementation choices that follow from it.

The generated C is the same portable C99 whatever the target, and runs bit-exact on
every core of the target matrix (docs/portability.md). The target only picks, among
implementations that give identical results (one Python model, one set of proofs), the
cheaper one for the core, and the C dialect the build files ask for:

- the square root of the fixed-point header (<prefix>_sqrt_round32, used by tilt and
  heading): Newton's iteration, two 32-bit divisions from a linear seed, where division is
  fast; a bit-by-bit loop with no division where it is not. Estimated cycles per call,
  measured on the benchmarks' emulator and timing model (-O2, 417 inputs) when Newton took
  three divisions: Cortex-M3 Newton 106, bit-by-bit 171; Cortex-M0+ Newton 420 (three
  calls of libgcc's __aeabi_uidiv), bit-by-bit 182. The seeded two-step Newton took 70 est.
  cycles off lc_heading on M3-O2 (890 -> 820) and 379 on M0+-O2 (2608 -> 2229; benchmarks.run,
  three roots a call). End to end, docs/portability.md gives heading and the compass step on
  the M0+ for both roots, with the command that measured them;
- the build files' C dialect: gnu99 for AVR, so that avr-gcc knows the `__flash` address
  space and <PREFIX>_ROM puts the constant tables in program memory (the sources are
  strict C99 either way; in c99 mode the tables are copied to SRAM); c99 elsewhere;
- on_device_fit: whether the on-device fits (<prefix>_cal_fit.c: min/max and ellipse;
  <prefix>_cal3d.c, <prefix>_cal3d_online.c: sphere and ellipsoid; <prefix>_cal_num.c,
  their shared integer steps) are generated at all.

Left alone on every target, measured: atan2's one division per call. On the Cortex-M0+
libgcc's __aeabi_uidiv (123 estimated cycles with its call) beats a 16-step restoring
division loop written for the ratio (251), so the division stays.

long_multiply is recorded (manifest, report) but selects nothing yet: the kernels' 64-bit
products (heading's cross products, the fits' moment sums) have no cheaper exact form on
a core without UMULL/SMULL; the footprint lists the helper they call (__aeabi_lmul,
__muldi3)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Core:
    """The facts of one core family that the generated C's cost depends on."""

    name: str
    title: str
    int_bits: int             # width of int (16 on AVR and MSP430)
    hardware_divide: bool     # 32-bit UDIV/DIVU in the instruction set
    long_multiply: bool       # 32 x 32 -> 64 in one instruction (UMULL/SMULL, MULH/MULHU)
    program_memory: bool = False   # constant tables need a separate address space (AVR: __flash)


CORES: dict[str, Core] = {c.name: c for c in (
    Core("generic", "a generic 32-bit core (no target given)", 32, True, True),
    Core("host", "the build machine (x86-64, AArch64)", 32, True, True),
    Core("cortex-m0", "Arm Cortex-M0 (ARMv6-M)", 32, False, False),
    Core("cortex-m0plus", "Arm Cortex-M0+ (ARMv6-M: RP2040, STM32G0/L0, SAMD21)", 32, False, False),
    Core("cortex-m23", "Arm Cortex-M23 (ARMv8-M Baseline)", 32, True, False),
    Core("cortex-m3", "Arm Cortex-M3 (ARMv7-M: STM32F1, LPC17xx)", 32, True, True),
    Core("cortex-m4", "Arm Cortex-M4 (ARMv7E-M, DSP)", 32, True, True),
    Core("cortex-m7", "Arm Cortex-M7 (ARMv7E-M, DSP)", 32, True, True),
    Core("cortex-m33", "Arm Cortex-M33 (ARMv8-M Mainline, DSP)", 32, True, True),
    Core("rv32imc", "RISC-V RV32IMC (ESP32-C3, GD32VF103, CH32V103)", 32, True, True),
    Core("rv32ec", "RISC-V RV32EC, no M extension (CH32V003)", 32, False, False),
    Core("avr", "AVR 8-bit (megaAVR: ATmega328P, ATmega1284P)", 16, False, False, program_memory=True),
    Core("msp430", "TI MSP430 16-bit", 16, False, False),
)}
DEFAULT_CORE = "generic"
SQRT_METHODS = {
    "newton": "Newton's iteration from a linear seed, two 32-bit divisions, one correction",
    "bitwise": "bit-by-bit (restoring) square root, 16 steps of shift, compare and subtract, no division",
}


@dataclass(frozen=True)
class TargetDesign:
    core: Core
    int_bits: int
    hardware_divide: bool
    long_multiply: bool
    flash_bytes: int | None           # budget, None: not checked
    ram_bytes: int | None
    on_device_fit: bool
    clock_hz: int | None = None       # None: no CPU load stated

    @property
    def sqrt(self) -> str:
        """The square root the fixed-point header gets (a key of SQRT_METHODS)."""
        return "newton" if self.hardware_divide else "bitwise"

    @property
    def c_standard(self) -> str:
        """The C dialect of the library's build files."""
        return "gnu99" if self.core.program_memory else "c99"

    def as_dict(self) -> dict[str, Any]:
        """The manifest's "target" entry: the resolved facts, the budgets and what they chose."""
        return {
            "core": self.core.name,
            "title": self.core.title,
            "int_bits": self.int_bits,
            "hardware_divide": self.hardware_divide,
            "long_multiply": self.long_multiply,
            "flash_bytes": self.flash_bytes,
            "ram_bytes": self.ram_bytes,
            "on_device_fit": self.on_device_fit,
            "clock_hz": self.clock_hz,
            "choices": {
                "sqrt": {"method": self.sqrt, "what": SQRT_METHODS[self.sqrt],
                         "why": "hardware divide" if self.hardware_divide else "no hardware divide"},
                "c_standard": {"value": self.c_standard,
                               "why": ("avr-gcc's __flash (tables in program memory) needs GNU C"
                                       if self.core.program_memory else "strict C99")},
            },
        }


def design_target(spec) -> TargetDesign:
    """The target of a design.spec.TargetSpec (None: the spec has no [target]), its "auto"
    values taken from the core."""
    if spec is None:
        core = CORES[DEFAULT_CORE]
        return TargetDesign(core, core.int_bits, core.hardware_divide, core.long_multiply, None, None, True)
    core = CORES[spec.core]

    def given(value, default):
        return default if value is None else value

    return TargetDesign(core, given(spec.int_bits, core.int_bits), given(spec.hardware_divide, core.hardware_divide),
                        given(spec.long_multiply, core.long_multiply), spec.flash_bytes, spec.ram_bytes,
                        spec.on_device_fit, spec.clock_hz)
