# libcompass example firmware, CMake route (add_subdirectory of the generated library).
#   cmake -S examples/firmware -B build/fw \
#         -DCMAKE_TOOLCHAIN_FILE=$PWD/libcompass/cmake/arm-none-eabi.cmake -DCMAKE_BUILD_TYPE=MinSizeRel
#   cmake --build build/fw
#   qemu-system-arm -M mps2-an385 -nographic -monitor none -serial none -chardev stdio,id=sh0 \
#         -semihosting-config enable=on,target=native,chardev=sh0 -kernel build/fw/fw.elf
cmake_minimum_required(VERSION 3.13)
project(libcompass_firmware LANGUAGES C)

set(LIBCOMPASS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../../libcompass" CACHE PATH "the generated libcompass/")
set(LOG_COUNT 2000 CACHE STRING "log samples built into the image")
# libcompass/ is outside this tree: name a binary directory for it.
add_subdirectory("${LIBCOMPASS_DIR}" libcompass)

# The sensor log as a C header, made at build time (needs the compassgen package).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(LOG_HEADER "${CMAKE_CURRENT_BINARY_DIR}/log_data.h")
add_custom_command(
    OUTPUT "${LOG_HEADER}"
    COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/make_log.py"
            --out "${LOG_HEADER}" --count ${LOG_COUNT}
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/make_log.py"
    COMMENT "Writing log_data.h from the RepoIMU recording")

add_executable(fw main.c startup.c semihost.c lineout.c "${LOG_HEADER}")
set_target_properties(fw PROPERTIES SUFFIX ".elf" C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_include_directories(fw PRIVATE "${CMAKE_CURRENT_BINARY_DIR}")
target_compile_options(fw PRIVATE -Wall -Wextra -Werror)
target_link_libraries(fw PRIVATE lc::compass)
target_link_options(fw PRIVATE -nostartfiles "-T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an385.ld"
                    "-Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/fw.map")
set_property(TARGET fw APPEND PROPERTY LINK_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/mps2_an385.ld")
