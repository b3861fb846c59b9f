cmake_minimum_required(VERSION 3.20)
project(carmen VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the simulator and the benchmarks are meaningless in Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CARMEN_NATIVE "Tune for the build machine (-march=native)" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(CFITSIO REQUIRED IMPORTED_TARGET cfitsio)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(verilator HINTS $ENV{VERILATOR_ROOT} /usr/share/verilator)

# Warnings and code-generation flags live on INTERFACE targets; no global flag edits.
add_library(carmen_warnings INTERFACE)
add_library(carmen::warnings ALIAS carmen_warnings)
target_compile_options(carmen_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual
  # GCC 12 reports false positives inside its own AVX-512 intrinsics when Eigen vectorises.
  -Wno-maybe-uninitialized)

add_library(carmen_codegen INTERFACE)
add_library(carmen::codegen ALIAS carmen_codegen)
if(CARMEN_NATIVE)
  target_compile_options(carmen_codegen INTERFACE -march=native)
endif()

# carmen_add_gtest(<name> SOURCES ... LIBS ... [LABELS ...])
# One executable per test file group; each TEST is listed by ctest.
function(carmen_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main carmen::warnings)
  if(ARG_LABELS)
    gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

enable_testing()
include(GoogleTest)

add_subdirectory(golden_model)
add_subdirectory(hls)
add_subdirectory(host)
add_subdirectory(testbench/tools)
add_subdirectory(testbench/stress)
add_subdirectory(testbench/hls)
add_subdirectory(testbench)

# The build and tests of a machine without Verilator (scripts/test_without_verilator.sh), in a
# tree of their own: about 10 minutes, so labelled slow.
add_test(NAME no_verilator
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/test_without_verilator.sh
          ${PROJECT_BINARY_DIR}/no_verilator)
set_tests_properties(no_verilator PROPERTIES LABELS slow TIMEOUT 3600)
