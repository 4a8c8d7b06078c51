# Generated from compass.toml by compassgen 0.1.0 (spec SHA-256 f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit: change the spec and regenerate.
#
# The generated library as a static library for firmware (any C99 toolchain, e.g.
# arm-none-eabi-gcc with -mcpu=cortex-m3 -mthumb from your toolchain file; one is in
# cmake/arm-none-eabi.cmake). Use from your project:
#
#   add_subdirectory(<library>)
#   target_link_libraries(your_firmware PRIVATE lc::compass)
#
# The target is named after the prefix (lc_compass), so libraries generated with
# different prefixes build side by side in one firmware. The C standard below (C99; GNU99
# for AVR, whose __flash keeps the tables in program memory) applies to this library's own
# sources only (a target property); no optimisation, warning or target flags are set here:
# yours apply.
cmake_minimum_required(VERSION 3.13)
project(lc_compass LANGUAGES C)

add_library(lc_compass STATIC
    src/lc_atan2.c
    src/lc_cal.c
    src/lc_cal3d.c
    src/lc_cal3d_online.c
    src/lc_cal_fit.c
    src/lc_cal_num.c
    src/lc_compass.c
    src/lc_disturbance.c
    src/lc_fir.c
    src/lc_frame.c
    src/lc_heading.c
    src/lc_iir.c
    src/lc_limit.c
    src/lc_mean.c
    src/lc_median.c
    src/lc_median_average.c
    src/lc_median_average_block.c
    src/lc_moving_average.c
    src/lc_setreset.c
    src/lc_wmm_table.c
)
add_library(lc::compass ALIAS lc_compass)
target_include_directories(lc_compass PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_target_properties(lc_compass PROPERTIES
    OUTPUT_NAME lc_compass
    C_STANDARD 99
    C_STANDARD_REQUIRED ON
    C_EXTENSIONS OFF
)
