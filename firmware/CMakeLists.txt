# firmware/CMakeLists.txt — offline build of both ATmega2560 images with Debian's toolchain and Arduino core.
#
#   cmake -S firmware -B build/avr -DCMAKE_TOOLCHAIN_FILE=tools/cmake/avr-gcc.cmake
#   cmake --build build/avr -j2        (or simply tools/build_avr.sh)
#
# Produces synhand-fingers.elf/.hex/.lst and synhand-thumb.elf/.hex/.lst and prints avr-size for
# each. The native build (core, tests, simulator) is the top-level CMakeLists.txt.
cmake_minimum_required(VERSION 3.16)

if(NOT CMAKE_TOOLCHAIN_FILE)
  get_filename_component(CMAKE_TOOLCHAIN_FILE "${CMAKE_CURRENT_SOURCE_DIR}/../tools/cmake/avr-gcc.cmake" ABSOLUTE)
endif()

project(synhand_avr C CXX ASM)

get_filename_component(SYNHAND_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
include(${SYNHAND_ROOT}/tools/cmake/avr_flags.cmake)
include(${SYNHAND_ROOT}/tools/cmake/build_id.cmake)

set(ARDUINO_AVR_DIR /usr/share/arduino/hardware/arduino/avr CACHE PATH
    "Arduino AVR core (Debian package arduino-core-avr)")
if(NOT EXISTS ${ARDUINO_AVR_DIR}/cores/arduino/Arduino.h)
  message(FATAL_ERROR "no Arduino AVR core at ${ARDUINO_AVR_DIR} (apt-get install arduino-core-avr)")
endif()

# The defines PlatformIO's Arduino framework adds by itself (ARDUINO = the core's version, 1.8.7).
set(SYNHAND_ARDUINO_DEFINES F_CPU=${SYNHAND_AVR_F_CPU} ARDUINO=10807 ARDUINO_AVR_MEGA2560 ARDUINO_ARCH_AVR)

# synhand_apply_ini_flags(<target> <flags>): -D -> definitions, -std=c++/gnu++ -> C++ only,
# anything else -> options of every language.
function(synhand_apply_ini_flags target)
  foreach(f IN LISTS ARGN)
    if(f MATCHES "^-D(.+)$")
      target_compile_definitions(${target} PRIVATE ${CMAKE_MATCH_1})
    elseif(f MATCHES "^-std=(gnu|c)\\+\\+")
      target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${f}>)
    elseif(f MATCHES "^-std=")
      target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:C>:${f}>)
    else()
      target_compile_options(${target} PRIVATE ${f})
    endif()
  endforeach()
endfunction()

set(SYNHAND_INI ${SYNHAND_ROOT}/platformio.ini)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SYNHAND_INI})
synhand_avr_flags(${SYNHAND_INI} fingers SYNHAND_FLAGS_FINGERS)
synhand_avr_flags(${SYNHAND_INI} thumb SYNHAND_FLAGS_THUMB)
synhand_ini_get(${SYNHAND_INI} synhand avr_flags SYNHAND_FLAGS_COMMON)

# --- the Arduino core, as an LTO archive (init(), millis()/micros(), main() calling setup/loop) ---
file(GLOB ARDUINO_CORE_SOURCES
  ${ARDUINO_AVR_DIR}/cores/arduino/*.c
  ${ARDUINO_AVR_DIR}/cores/arduino/*.cpp
  ${ARDUINO_AVR_DIR}/cores/arduino/*.S)
add_library(arduino_core STATIC ${ARDUINO_CORE_SOURCES})
target_include_directories(arduino_core PUBLIC
  ${ARDUINO_AVR_DIR}/cores/arduino
  ${ARDUINO_AVR_DIR}/variants/mega
  ${ARDUINO_AVR_DIR}/libraries/EEPROM/src)
target_compile_definitions(arduino_core PUBLIC ${SYNHAND_ARDUINO_DEFINES})
synhand_apply_ini_flags(arduino_core ${SYNHAND_FLAGS_COMMON})
# Third-party code: its warnings are not ours to fix.
target_compile_options(arduino_core PRIVATE -w)

# --- the portable core, compiled once for both images (it knows no role) ---
file(GLOB_RECURSE SYNHAND_CORE_SOURCES CONFIGURE_DEPENDS ${SYNHAND_ROOT}/firmware/core/*.cpp)
add_library(synhand_core_avr STATIC ${SYNHAND_CORE_SOURCES})
target_include_directories(synhand_core_avr PUBLIC ${SYNHAND_ROOT}/firmware)
target_compile_definitions(synhand_core_avr PRIVATE ${SYNHAND_ARDUINO_DEFINES})
synhand_apply_ini_flags(synhand_core_avr ${SYNHAND_FLAGS_COMMON})

# --- build id: any edit of a hashed source re-runs this configure step and changes the id ---
synhand_build_id(${SYNHAND_ROOT} SYNHAND_BUILD_ID SYNHAND_HASHED_FILES)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SYNHAND_HASHED_FILES})
message(STATUS "synhand build id: ${SYNHAND_BUILD_ID}")

file(GLOB SYNHAND_AVR_SOURCES CONFIGURE_DEPENDS ${SYNHAND_ROOT}/firmware/avr/*.cpp ${SYNHAND_ROOT}/firmware/avr/*.S)
# Only main.cpp sees the id, so a new id recompiles one file.
set_source_files_properties(${SYNHAND_ROOT}/firmware/avr/main.cpp PROPERTIES
  COMPILE_DEFINITIONS SYNHAND_BUILD_ID=${SYNHAND_BUILD_ID})

foreach(role fingers thumb)
  string(TOUPPER ${role} ROLE)
  set(image synhand-${role})
  add_executable(${image} ${SYNHAND_AVR_SOURCES})
  set_target_properties(${image} PROPERTIES SUFFIX ".elf")
  target_include_directories(${image} PRIVATE ${SYNHAND_ROOT}/firmware)
  target_compile_definitions(${image} PRIVATE ${SYNHAND_ARDUINO_DEFINES})
  synhand_apply_ini_flags(${image} ${SYNHAND_FLAGS_${ROLE}})
  # The map file shows where every byte of RAM went.
  target_link_options(${image} PRIVATE -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${image}.map)
  target_link_libraries(${image} PRIVATE synhand_core_avr arduino_core m)
  add_custom_command(TARGET ${image} POST_BUILD
    COMMAND ${AVR_OBJCOPY} -O ihex -R .eeprom $<TARGET_FILE:${image}> ${image}.hex
    COMMAND ${AVR_OBJDUMP} -d $<TARGET_FILE:${image}> > ${image}.lst
    COMMAND ${AVR_SIZE} --mcu=${SYNHAND_AVR_MCU} -C $<TARGET_FILE:${image}>
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    COMMENT "${image}: hex, listing and size"
  )
endforeach()
