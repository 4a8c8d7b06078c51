#!/usr/bin/env bash
# Idempotent check/installer for the C toolchain the C quality tests need:
#   gcc, clang, arm-none-eabi-gcc (+ newlib headers), cppcheck (+ MISRA addon),
#   chromium (the HTML report is rendered headless in a test).
#   qemu-system-arm + cmake (tests/firmware/test_firmware.py: the example firmware, built with
#   Make and CMake, runs on an emulated Cortex-M3).
#   The target matrix (targets/, tests/targets/test_targets.py, tests/targets/test_portability.py):
#   gcc-avr + avr-libc + simavr (AVR), gcc-riscv64-unknown-elf + picolibc + qemu-system-misc
#   (RV32IMC/RV32EC under qemu-system-riscv32), llvm (llvm-objdump/nm/size for MSP430
#   objects, which clang --target=msp430 compiles).
# All present  -> prints what it found, exit 0, installs nothing.
# Missing+root -> apt-get update; apt-get install the Debian packages; re-check.
# Missing+user -> prints exactly what to install, exit 1.
set -euo pipefail

APT_PACKAGES="gcc gcc-arm-none-eabi libnewlib-arm-none-eabi cppcheck clang chromium qemu-system-arm cmake frama-c-base gcc-avr avr-libc simavr gcc-riscv64-unknown-elf picolibc-riscv64-unknown-elf qemu-system-misc llvm"
MISRA_ADDON_DIRS="/usr/lib/x86_64-linux-gnu/cppcheck/addons /usr/lib/cppcheck/addons /usr/share/cppcheck/addons /usr/local/share/Cppcheck/addons"

first_line() { "$@" 2>&1 | head -n 1; }

missing=()

# check_command TOOL PACKAGE [VERSION-FLAG]: found (with the first line of its version) or missing.
check_command() {
    if command -v "$1" >/dev/null 2>&1; then
        printf 'found %-19s %s  (%s)\n' "$1:" "$(command -v "$1")" "$(first_line "$1" "${3:---version}")"
    else
        echo "MISSING $1"; missing+=("$2")
    fi
}

check_all() {
    missing=()
    check_command gcc gcc

    local clang_bin=""
    for c in clang clang-14; do
        if command -v "$c" >/dev/null 2>&1; then clang_bin=$c; break; fi
    done
    if [ -n "$clang_bin" ]; then
        echo "found clang:             $(command -v "$clang_bin")  ($(first_line "$clang_bin" --version))"
    else
        echo "MISSING clang"; missing+=(clang)
    fi

    if command -v arm-none-eabi-gcc >/dev/null 2>&1; then
        echo "found arm-none-eabi-gcc: $(command -v arm-none-eabi-gcc)  ($(first_line arm-none-eabi-gcc --version))"
        if printf '#include <stdint.h>\nint32_t lc_probe_v;\n' |
            arm-none-eabi-gcc -mcpu=cortex-m3 -mthumb -x c -c - -o /dev/null >/dev/null 2>&1; then
            echo "found arm-none-eabi newlib headers (stdint.h)"
        else
            echo "MISSING arm-none-eabi newlib headers (stdint.h)"; missing+=(libnewlib-arm-none-eabi)
        fi
    else
        echo "MISSING arm-none-eabi-gcc"; missing+=(gcc-arm-none-eabi libnewlib-arm-none-eabi)
    fi

    if command -v cppcheck >/dev/null 2>&1; then
        echo "found cppcheck:          $(command -v cppcheck)  ($(first_line cppcheck --version))"
        local addon="" d
        for d in $MISRA_ADDON_DIRS; do
            if [ -f "$d/misra.py" ]; then addon="$d/misra.py"; break; fi
        done
        if [ -n "$addon" ]; then
            echo "found cppcheck MISRA addon: $addon"
        else
            echo "MISSING cppcheck MISRA addon misra.py"; missing+=(cppcheck)
        fi
    else
        echo "MISSING cppcheck"; missing+=(cppcheck)
    fi

    check_command frama-c frama-c-base -version

    check_command chromium chromium

    check_command qemu-system-arm qemu-system-arm

    check_command cmake cmake

    check_command avr-gcc gcc-avr
    if printf '#include <avr/io.h>\nuint8_t lc_probe_v;\n' |
        avr-gcc -mmcu=atmega1284p -x c -c - -o /dev/null >/dev/null 2>&1; then
        echo "found avr-libc headers (avr/io.h)"
    else
        echo "MISSING avr-libc headers (avr/io.h)"; missing+=(avr-libc)
    fi
    check_command simavr simavr
    check_command riscv64-unknown-elf-gcc gcc-riscv64-unknown-elf
    if printf '#include <stdint.h>\nint32_t lc_probe_v;\n' |
        riscv64-unknown-elf-gcc -march=rv32imc -mabi=ilp32 --specs=picolibc.specs -x c -c - -o /dev/null >/dev/null 2>&1; then
        echo "found picolibc for riscv64-unknown-elf (stdint.h)"
    else
        echo "MISSING picolibc for riscv64-unknown-elf"; missing+=(picolibc-riscv64-unknown-elf)
    fi
    check_command qemu-system-riscv32 qemu-system-misc
    check_command llvm-objdump llvm
}

check_all
if [ "${#missing[@]}" -eq 0 ]; then
    echo "install-tools: all tools present"
    exit 0
fi

echo "install-tools: missing: ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
    echo "Not root; install with:" >&2
    echo "  sudo apt-get update && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y $APT_PACKAGES" >&2
    exit 1
fi

apt-get update
DEBIAN_FRONTEND=noninteractive apt-get install -y $APT_PACKAGES </dev/null

echo "install-tools: re-checking after install"
check_all
if [ "${#missing[@]}" -ne 0 ]; then
    echo "install-tools: still missing after apt-get install: ${missing[*]}" >&2
    exit 1
fi
echo "install-tools: all tools present"
