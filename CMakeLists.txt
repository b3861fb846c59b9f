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
option(CARMEN_SANITIZE "AddressSanitizer and UndefinedBehaviorSanitizer on everything compiled \
(forces CARMEN_NATIVE off)" OFF)
if(CARMEN_SANITIZE AND CARMEN_NATIVE)
  message(STATUS "CARMEN_SANITIZE: CARMEN_NATIVE forced off")
  set(CARMEN_NATIVE OFF CACHE BOOL "Tune for the build machine (-march=native)" FORCE)
endif()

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

# carmen::codegen: the target ISA and the sanitizers, linked by everything the project compiles
# (libraries, carmen, tests, benchmarks, the Verilated models). CARMEN_SANITIZE_FLAGS is also
# what carmen's rtl and hls backends compile their run-time models with (host/CMakeLists.txt).
add_library(carmen_codegen INTERFACE)
add_library(carmen::codegen ALIAS carmen_codegen)
if(CARMEN_NATIVE)
  target_compile_options(carmen_codegen INTERFACE -march=native)
endif()
set(CARMEN_SANITIZE_FLAGS "")
set(CARMEN_VERILATOR_RUNTIME_FLAGS "")
set(CARMEN_VERILATED_FLAGS "")
if(CARMEN_SANITIZE)
  # Any UB report fails the run (no recovery); frame pointers and -g for readable stacks.
  set(CARMEN_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer -g)
  target_compile_options(carmen_codegen INTERFACE ${CARMEN_SANITIZE_FLAGS})
  target_link_options(carmen_codegen INTERFACE ${CARMEN_SANITIZE_FLAGS})
  # Verilator's code in the models that trace (the core benches' models and those carmen builds)
  # is not held to every UBSan check; ASan stays on everywhere. Its runtime library (OPT_GLOBAL:
  # verilated*.cpp and GTKWave's FST writer fstapi.c, third-party code that stores words at
  # unaligned addresses and shifts negative values left) is compiled without UBSan; the C++ it
  # generates (OPT_FAST, OPT_SLOW) without the alignment check alone, as its trace functions
  # inline verilated_trace.h, which keeps 64-bit values in a buffer of 32-bit words on purpose
  # (x86-64 allows both). carmen's own code, the benches and the narrowing bench's model (which
  # does not trace) keep every check.
  set(CARMEN_VERILATOR_RUNTIME_FLAGS -fno-sanitize=undefined)
  set(CARMEN_VERILATED_FLAGS -fno-sanitize=alignment)
endif()

# carmen_add_gtest(<name> SOURCES ... LIBS ... [LABELS ...])
# One executable per test file group; each TEST is listed by ctest.
function(carmen_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main carmen::warnings
    carmen::codegen)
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
add_subdirectory(testbench/formal)
add_subdirectory(testbench/hls)
add_subdirectory(testbench)

# The build and tests of a machine without Verilator (scripts/test_without_verilator.sh), in a
# tree of their own: about 10 minutes, so labelled slow.
add_test(NAME no_verilator
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/test_without_verilator.sh
          ${PROJECT_BINARY_DIR}/no_verilator)
set_tests_properties(no_verilator PROPERTIES LABELS slow TIMEOUT 3600)

# Issue 15's design study (scripts/carmen_study.sh) end to end: every stage and the report writer
# on a few frames each (--smoke, under a minute, in the default run; its models cached in its own
# directory), and the full study (label slow, about 20 minutes; the RTL model in the user's model
# cache). Both write their data and report under the build tree, never docs/.
add_test(NAME carmen_study_smoke
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/carmen_study.sh --smoke --carmen $<TARGET_FILE:carmen>
          --out ${PROJECT_BINARY_DIR}/study_smoke --docs ${PROJECT_BINARY_DIR}/study_smoke/docs)
set_tests_properties(carmen_study_smoke PROPERTIES TIMEOUT 600)
add_test(NAME carmen_study
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/carmen_study.sh --carmen $<TARGET_FILE:carmen>
          --out ${PROJECT_BINARY_DIR}/study_test --docs ${PROJECT_BINARY_DIR}/study_test/docs)
set_tests_properties(carmen_study PROPERTIES LABELS slow TIMEOUT 5400)

# The default suite built with -DCARMEN_SANITIZE=ON and run under ASan, LSan and UBSan
# (scripts/test_sanitize.sh), in a tree of its own, labelled sanitize (README gives its time).
add_test(NAME sanitize
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/test_sanitize.sh ${PROJECT_BINARY_DIR}/sanitize)
set_tests_properties(sanitize PROPERTIES LABELS sanitize TIMEOUT 14400)

# carmen built portable (-DCARMEN_NATIVE=OFF) and a tiny flow run under valgrind's memcheck
# (scripts/test_valgrind.sh), in a tree of its own, labelled sanitize (README gives its time).
find_program(CARMEN_VALGRIND valgrind)
if(CARMEN_VALGRIND)
  add_test(NAME valgrind
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/test_valgrind.sh ${PROJECT_BINARY_DIR}/portable)
  set_tests_properties(valgrind PROPERTIES LABELS sanitize TIMEOUT 3600)
endif()
