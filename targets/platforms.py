"""The targets of the matrix: how to compile for each, how wide its int is, which
emulator runs it and where its memory is. One Target record per core; everything else
(probe builds, footprints, tests, docs tables) walks TARGETS."""
from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass, field, replace
from functools import lru_cache

# Library sources are compiled with the project's strict warning set on every target
# (tests/ctools.py WARN_FLAGS): on a 16-bit-int target -Wconversion sees every promotion.
STRICT = ("-std=c99", "-pedantic", "-Wall", "-Wextra", "-Wconversion", "-Wsign-conversion", "-Werror",
          "-Wshadow", "-Wcast-qual", "-Wstrict-prototypes", "-Wmissing-prototypes", "-Wundef")
# The probe and the target glue: C99 with the usual warnings (the glue uses GNU asm).
HARNESS = ("-std=gnu99", "-Wall", "-Wextra", "-Werror")


@dataclass(frozen=True)
class Board:
    """An emulated board: the QEMU machine (or simavr core) and its memory for the probe
    image's linker script."""

    name: str
    flash_origin: str = "0x00000000"
    flash_length: str = "4M"
    ram_origin: str = "0x20000000"
    ram_length: str = "4M"


@dataclass(frozen=True)
class Target:
    name: str                    # id in tests, tables and results.json
    title: str                   # what the tables say
    cc: str                      # the compiler executable
    arch: tuple[str, ...]        # target flags, for every file
    int_bits: int                # width of int: 16 on AVR and MSP430
    io: tuple[str, ...] = ()     # target glue in targets/csrc/ (empty: compile only)
    board: Board | None = None   # linker script from csrc/probe.ld.in (None: the toolchain's own)
    link: tuple[str, ...] = ()   # link flags after the objects
    emulator: tuple[str, ...] = ()  # argv; "{elf}" is the image
    counter: str = ""            # what probe_counter() counts ("" = none)
    binutils: str = ""           # prefix of objdump/nm/size ("llvm-" for LLVM's, "" for the host's)
    packages: tuple[str, ...] = ()  # Debian packages (scripts/install-tools.sh installs them)
    note: str = ""
    extra_lib: tuple[str, ...] = field(default=())  # flags giving libgcc's multilib path
    std: str = "c99"             # the library's C dialect (gnu99: avr-gcc's __flash tables)
    rodata_in_ram: bool = False  # the linker copies .rodata to RAM (AVR: const data lives in .data)
    # (kernel, why) the probe leaves out on this target; compared on the others only
    omits: tuple[tuple[str, str], ...] = ()
    # the probe's optimisation level: -Os on AVR, as AVR firmware is built (at -O2 the whole
    # library with the 3-D fits does not fit the 1284P's 128 KB of flash)
    opt: str = "-O2"

    @property
    def omitted(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.omits)

    def expected(self, checksums: dict[str, str]) -> dict[str, str]:
        """The host's checksums of the kernels this target runs."""
        return {k: v for k, v in checksums.items() if k not in self.omitted}

    def strict(self) -> tuple[str, ...]:
        """STRICT in this target's dialect."""
        return tuple(f"-std={self.std}" if f.startswith("-std=") else f for f in STRICT)

    @property
    def runs(self) -> bool:
        return bool(self.emulator)

    def tool(self, name: str) -> str:
        """objdump/nm/size of this target's binutils."""
        return f"{self.binutils}{name}"

    def missing_tools(self) -> list[str]:
        tools = [self.cc, self.tool("objdump"), self.tool("nm")]
        if self.emulator:
            tools.append(self.emulator[0])
        return [t for t in tools if t != "{elf}" and shutil.which(t) is None]


def _qemu_arm(machine: str) -> tuple[str, ...]:
    return ("qemu-system-arm", "-M", machine, "-nographic", "-monitor", "none", "-serial", "none",
            "-semihosting-config", "enable=on,target=native", "-kernel", "{elf}")


def _qemu_riscv(cpu: str) -> tuple[str, ...]:
    # -icount shift=0: one instruction per virtual nanosecond, so minstret counts exactly
    return ("qemu-system-riscv32", "-M", "virt", "-cpu", cpu, "-bios", "none", "-nographic", "-monitor", "none",
            "-icount", "shift=0", "-kernel", "{elf}")


ARM_IO = ("io_arm.c", "mem.c")
ARM_LINK = ("-nostdlib", "-lgcc")
ARM_PACKAGES = ("gcc-arm-none-eabi", "libnewlib-arm-none-eabi", "qemu-system-arm")
MPS2 = Board("mps2")
RISCV_IO = ("start_riscv.S", "io_riscv.c", "mem.c")
RISCV_BOARD = Board("virt", flash_origin="0x80000000", flash_length="1M", ram_origin="0x80100000", ram_length="1M")
RISCV_PACKAGES = ("gcc-riscv64-unknown-elf", "picolibc-riscv64-unknown-elf", "qemu-system-misc")

# The ATmega1284P under simavr, once in strict C99 (const tables are SRAM data there) and
# once in GNU C, the generated build files' dialect for an AVR target (tables in flash).
AVR = Target("avr", "AVR ATmega1284P (8-bit, 16-bit int)", "avr-gcc", ("-mmcu=atmega1284p",), 16,
             io=("io_avr.c",), emulator=("simavr", "-m", "atmega1284p", "-f", "16000000", "{elf}"),
             counter="cycles", binutils="avr-", packages=("gcc-avr", "avr-libc", "simavr"), rodata_in_ram=True,
             opt="-Os", note="simavr, -Os; cycles from Timer1 at the CPU clock",
             omits=(("wmm_table", "in strict C99 its 14 KB of constant tables are SRAM data (copied at start-up) "
                                  "and do not fit the 16 KB with the probe: on AVR use GNU C (the avr-flash row)"),))
AVR_FLASH = replace(AVR, name="avr-flash", title="AVR ATmega1284P, GNU C (tables in flash)", std="gnu99", omits=(),
                    note="simavr, -Os; the library in -std=gnu99 (the generated build files' dialect for an AVR "
                         "target), where <PREFIX>_ROM is __flash")

TARGETS: tuple[Target, ...] = (
    Target("host", "host (x86-64 gcc)", "gcc", (), 32, io=("io_host.c",), emulator=("{elf}",),
           note="the reference output"),
    Target("cortex-m0plus", "Cortex-M0+ (ARMv6-M)", "arm-none-eabi-gcc", ("-mcpu=cortex-m0plus", "-mthumb"), 32,
           io=ARM_IO, board=Board("microbit", flash_length="256K", ram_length="16K"), link=ARM_LINK,
           emulator=_qemu_arm("microbit"), binutils="arm-none-eabi-", packages=ARM_PACKAGES,
           note="QEMU microbit (nRF51, Cortex-M0: the same ARMv6-M instruction set, no divide, "
                "32-bit multiply only), 16 KB RAM"),
    Target("cortex-m3", "Cortex-M3 (ARMv7-M)", "arm-none-eabi-gcc", ("-mcpu=cortex-m3", "-mthumb"), 32,
           io=ARM_IO, board=MPS2, link=ARM_LINK, emulator=_qemu_arm("mps2-an385"), binutils="arm-none-eabi-",
           packages=ARM_PACKAGES, note="QEMU mps2-an385"),
    Target("cortex-m4", "Cortex-M4 (ARMv7E-M, DSP)", "arm-none-eabi-gcc",
           ("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=soft"), 32, io=ARM_IO, board=MPS2, link=ARM_LINK,
           emulator=_qemu_arm("mps2-an386"), binutils="arm-none-eabi-", packages=ARM_PACKAGES,
           note="QEMU mps2-an386; the FIR's SMLAD path"),
    Target("cortex-m7", "Cortex-M7 (ARMv7E-M, DSP)", "arm-none-eabi-gcc",
           ("-mcpu=cortex-m7", "-mthumb", "-mfloat-abi=soft"), 32, io=ARM_IO, board=MPS2, link=ARM_LINK,
           emulator=_qemu_arm("mps2-an500"), binutils="arm-none-eabi-", packages=ARM_PACKAGES,
           note="QEMU mps2-an500; the FIR's SMLAD path"),
    Target("cortex-m33", "Cortex-M33 (ARMv8-M Mainline, DSP)", "arm-none-eabi-gcc",
           ("-mcpu=cortex-m33", "-mthumb", "-mfloat-abi=soft"), 32, io=ARM_IO,
           board=Board("mps2-an505", flash_origin="0x10000000", ram_origin="0x38000000", ram_length="2M"),
           link=ARM_LINK, emulator=_qemu_arm("mps2-an505"), binutils="arm-none-eabi-", packages=ARM_PACKAGES,
           note="QEMU mps2-an505, secure state; the FIR's SMLAD path"),
    Target("rv32imc", "RISC-V RV32IMC", "riscv64-unknown-elf-gcc",
           ("-march=rv32imc_zicsr", "-mabi=ilp32", "--specs=picolibc.specs"), 32, io=RISCV_IO, board=RISCV_BOARD,
           # libgcc by path: -lgcc finds the rv64 default (no multilib matches rv32imc_zicsr)
           link=("-nostdlib", "-nostartfiles"), extra_lib=("-march=rv32im", "-mabi=ilp32"),
           emulator=_qemu_riscv("rv32"), counter="instructions",
           binutils="riscv64-unknown-elf-", packages=RISCV_PACKAGES,
           note="QEMU virt; instruction counts from minstret under -icount"),
    Target("rv32ec", "RISC-V RV32EC (16 registers, no multiply/divide)", "riscv64-unknown-elf-gcc",
           ("-march=rv32ec_zicsr", "-mabi=ilp32e", "--specs=picolibc.specs"), 32, io=RISCV_IO, board=RISCV_BOARD,
           link=("-nostdlib", "-nostartfiles"), extra_lib=("-march=rv32e", "-mabi=ilp32e"),
           emulator=_qemu_riscv("rv32,e=true,i=false,h=false"), counter="instructions",
           binutils="riscv64-unknown-elf-", packages=RISCV_PACKAGES,
           note="QEMU virt with an RV32E core (CH32V003 class)"),
    AVR,
    AVR_FLASH,
    Target("msp430", "MSP430 (16-bit, 16-bit int)", "clang", ("--target=msp430", "-ffreestanding"), 16,
           binutils="llvm-", packages=("clang", "llvm"),
           note="compile and clang --analyze only: Debian 12 has no MSP430 C library, linker or runtime "
                "(no gcc-msp430), and mspdebug's simulator needs a linked image"),
)

BY_NAME = {t.name: t for t in TARGETS}


@lru_cache(maxsize=None)
def libgcc(target: Target) -> tuple[str, ...]:
    """The libgcc of a multilib that `-lgcc` would not find (rv32e, rv32imc), as a path."""
    if not target.extra_lib:
        return ()
    out = subprocess.run([target.cc, *target.extra_lib, "-print-libgcc-file-name"], capture_output=True,
                         text=True, check=True).stdout.strip()
    return (out,)


def apt_packages() -> list[str]:
    """Every Debian package the matrix needs, once each, in table order."""
    seen: list[str] = []
    for t in TARGETS:
        for p in t.packages:
            if p not in seen:
                seen.append(p)
    return seen
