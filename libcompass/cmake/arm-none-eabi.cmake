# Generated from compass.toml by compassgen 0.1.0 (spec SHA-256 f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit: change the spec and regenerate.
#
# A CMake toolchain file for Arm Cortex-M with the GNU Arm Embedded toolchain
# (Debian: gcc-arm-none-eabi libnewlib-arm-none-eabi), for a firmware that uses this
# library through its CMakeLists.txt:
#
#   cmake -S your_firmware -B build -DCMAKE_TOOLCHAIN_FILE=<library>/cmake/arm-none-eabi.cmake -DARM_CPU=cortex-m3
#
# ARM_CPU (default cortex-m3) selects -mcpu; the library needs no other flag.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# no OS, no crt0 to link a test program against: test the compiler with a static library
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
if(NOT ARM_CPU)
    set(ARM_CPU cortex-m3)
endif()
set(CMAKE_C_FLAGS_INIT "-mcpu=${ARM_CPU} -mthumb -ffunction-sections -fdata-sections")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-mcpu=${ARM_CPU} -mthumb -Wl,--gc-sections")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
