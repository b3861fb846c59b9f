# testbench/: Verilator models of rtl/ checked bit for bit against the golden integer reference
# (carmen::quant) and cycle for cycle against the cycle model (hls/include/carmen_hls/latency.h).
#
# Build chain per configuration (a precision file and a lane count), nothing numeric typed in:
#   carmen_rtl_make_net      -> rtl_nets/test_net.json      (random CARMEN-shaped network, seeded)
#   carmen quantize          -> rtl_nets/<name>/manifest.json, *.mem images, carmen_core.vc
#                               (carmen_core's -G parameters, generated from the contract)
#   copy_parameters.cmake    -> rtl_nets/<name>.vc          (its -G lines, rewritten only when
#                               they change, so that re-quantising or a new source revision
#                               re-verilates no core)
#   verilate(... -f <name>.vc)-> Vcarmen_<name>             (the core with those parameters)
# verilate() runs Verilator once at configure time to learn the generated file names, but the
# parameters come from a directory that only the build writes, so the first configure verilates
# a bootstrap command file (the RTL's defaults). The generated file list can differ with the real
# parameters (a constant pool appears or not), and CMake learns the new list only by
# reconfiguring: target carmen_rtl_verilate runs every real verilation, after which the next
# build reconfigures by itself (scripts/build.sh builds it first, then everything).

if(NOT verilator_FOUND)
  message(STATUS "testbench: Verilator not found, RTL benches skipped")
  return()
endif()

# The RTL's sources in compilation order: rtl/files.f (also read by Verilator -F and by the
# synthesis scripts), then the simulation model of the iCE40 SPRAM primitive.
set(CARMEN_RTL_DIR ${PROJECT_SOURCE_DIR}/rtl)
file(STRINGS ${CARMEN_RTL_DIR}/files.f _rtl_files REGEX "\\.sv$")
set(CARMEN_RTL_SOURCES "")
foreach(_f IN LISTS _rtl_files)
  list(APPEND CARMEN_RTL_SOURCES ${CARMEN_RTL_DIR}/${_f})
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CARMEN_RTL_DIR}/files.f)
list(APPEND CARMEN_RTL_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sv/SB_SPRAM256KA.sv)

# Verilated code is built optimised whatever the build type (the benches simulate ~10^9
# lane-cycles). Each configuration is verilated twice: the checked model (Vcarmen_<name>) with
# assertions on and FST tracing compiled in (written only when CARMEN_FST=1), which every bench
# runs; and the speed model (Vcarmen_speed_<name>), the same RTL without either, which
# bench_rtl_speed times beside it and test_rtl_core's SpeedCore suite holds bit- and
# cycle-exact.
set(CARMEN_VERILATOR_SPEED_ARGS -O3 --x-assign fast --x-initial fast --output-split 0
    -I${CARMEN_RTL_DIR})
set(CARMEN_VERILATOR_ARGS ${CARMEN_VERILATOR_SPEED_ARGS} --assert --trace-fst)
set(CARMEN_VERILATED_OPT -O2)

set(CARMEN_RTL_NETS ${CMAKE_CURRENT_BINARY_DIR}/rtl_nets)
set(CARMEN_RTL_NET_SEED 11)
set(CARMEN_RTL_NET ${CARMEN_RTL_NETS}/test_net.json)
file(MAKE_DIRECTORY ${CARMEN_RTL_NETS})
set(CARMEN_RTL_ALT_NET ${CARMEN_RTL_NETS}/test_net_alt.json)
add_custom_command(OUTPUT ${CARMEN_RTL_NET} ${CARMEN_RTL_ALT_NET}
  COMMAND carmen_rtl_make_net ${CARMEN_RTL_NET} ${CARMEN_RTL_NET_SEED}
  COMMAND carmen_rtl_make_net ${CARMEN_RTL_ALT_NET} ${CARMEN_RTL_NET_SEED} alt
  DEPENDS carmen_rtl_make_net
  COMMENT "RTL benches: writing the test networks (seed ${CARMEN_RTL_NET_SEED})")

# The driver every bench and the rtl backend's model clock the core with (header-only).
add_library(carmen_tb_driver INTERFACE)
add_library(carmen::tb_driver ALIAS carmen_tb_driver)
target_include_directories(carmen_tb_driver INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# Every configuration's Verilated model in one library (one copy of the Verilator runtime);
# generated code is not held to the project's warnings, and its headers are system headers. The
# Verilated libraries are compiled with carmen::codegen, as the benches that include their
# headers are (the same ISA, and the sanitizers under CARMEN_SANITIZE).
add_library(carmen_rtl_models STATIC)
add_library(carmen::rtl_models ALIAS carmen_rtl_models)
target_link_libraries(carmen_rtl_models PRIVATE carmen::codegen)

# carmen_rtl_bench(<name> <source> [libraries...]): an executable that clocks the Verilated
# models through the driver: <source> and core_bench.cpp (the bench's slopes), linked with the
# models, the quantiser, the driver and the libraries given; the test networks' headers
# (CARMEN_RTL_NETS) and hls/include (system headers) on its include path.
function(carmen_rtl_bench name source)
  add_executable(${name} ${source} tests/core_bench.cpp)
  target_link_libraries(${name} PRIVATE carmen::rtl_models carmen::quant carmen::tb_driver
    ${ARGN} carmen::warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests
    ${CARMEN_RTL_NETS})
  target_include_directories(${name} SYSTEM PRIVATE ${PROJECT_SOURCE_DIR}/hls/include)
endfunction()

# The core benches.
carmen_rtl_bench(test_rtl_core tests/test_rtl_core.cpp GTest::gtest_main)

# Benchmark (not a test: throughput figures never gate a test run on a noisy machine): the
# simulation speed of every configuration, cycles per second on one core. core_bench.cpp for the
# bench's slopes; GTest only for the headers (rtl_configs.h, the fixture), nothing of it runs.
carmen_rtl_bench(bench_rtl_speed tests/bench_rtl_speed.cpp GTest::gtest benchmark::benchmark)

set(CARMEN_RTL_CONFIG_INCLUDES "")
set(CARMEN_RTL_VECTORS "")
set(CARMEN_RTL_VERILATED "")
set(CARMEN_RTL_CONFIG_STRUCTS "")
set(CARMEN_RTL_CONFIG_LIST "")
set(CARMEN_RTL_SPEED_CONFIG_LIST "")

# carmen_rtl_config(<name> <precision file> <lanes> <frames of the random-stall bench>
#                   <weight RAM: banks | spram | spram_pairs>): quantise, derive the
# parameters, verilate. With spram (an SPRAM a lane) or spram_pairs (an SPRAM a lane pair) the
# lanes keep their weights in iCE40 SPRAM (carmen_weights), which no image initialises: the bench
# loads them through the weight-load port after every power-up. The weight RAM's code is also
# kept in CARMEN_RTL_RAM_CODE_<name>.
set(CARMEN_RTL_ONLY "" CACHE STRING
  "Verilate only these RTL bench configurations (a list of names; empty: all)")
macro(carmen_rtl_config name precision lanes stall_frames weight_ram)
  if(CARMEN_RTL_ONLY STREQUAL "" OR "${name}" IN_LIST CARMEN_RTL_ONLY)
    carmen_rtl_config_add(${name} ${precision} ${lanes} ${stall_frames} ${weight_ram})
  endif()
endmacro()
macro(carmen_rtl_config_add name precision lanes stall_frames weight_ram)
  if("${weight_ram}" STREQUAL "banks")
    set(_ram_code 0)
    set(_by_port false)
  elseif("${weight_ram}" STREQUAL "spram")
    set(_ram_code 1)
    set(_by_port true)
  elseif("${weight_ram}" STREQUAL "spram_pairs")
    set(_ram_code 2)
    set(_by_port true)
  else()
    message(FATAL_ERROR
      "carmen_rtl_config(${name}): weight RAM '${weight_ram}' is not banks, spram or spram_pairs")
  endif()
  set(CARMEN_RTL_RAM_CODE_${name} ${_ram_code})
  set(_dir ${CARMEN_RTL_NETS}/${name})
  set(_vc ${CARMEN_RTL_NETS}/${name}.vc)
  # The network and its variant for the weight-load bench (same formats, other weights).
  add_custom_command(OUTPUT ${_dir}/manifest.json ${_dir}_alt/manifest.json
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_dir} ${_dir}_alt
    COMMAND carmen quantize --weights ${CARMEN_RTL_NET} --precision ${precision}
            --lanes ${lanes} --out ${_dir}
    COMMAND carmen quantize --weights ${CARMEN_RTL_ALT_NET} --precision ${precision}
            --lanes ${lanes} --out ${_dir}_alt
    DEPENDS carmen ${CARMEN_RTL_NET} ${CARMEN_RTL_ALT_NET} ${precision}
    COMMENT "RTL benches: quantising for ${name}")
  if(NOT EXISTS ${_vc})
    file(WRITE ${_vc} "// bootstrap: replaced at build time by ${_dir}/carmen_core.vc\n")
  endif()
  add_custom_command(OUTPUT ${_vc}
    COMMAND ${CMAKE_COMMAND} -DSOURCE=${_dir}/carmen_core.vc -DOUTPUT=${_vc}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/copy_parameters.cmake
    DEPENDS ${_dir}/manifest.json ${CMAKE_CURRENT_SOURCE_DIR}/cmake/copy_parameters.cmake
    COMMENT "RTL benches: carmen_core parameters for ${name}")
  # Test vectors as `carmen vectors` writes them for any flow: the bench replays them.
  add_custom_command(OUTPUT ${_dir}.vectors
    COMMAND carmen vectors --net ${_dir} --frames 300 --seed 17 --out ${_dir}.vectors > /dev/null
    DEPENDS carmen ${_dir}/manifest.json
    COMMENT "RTL benches: test vectors for ${name}")
  list(APPEND CARMEN_RTL_VECTORS ${_dir}.vectors)
  verilate(carmen_rtl_models
    SOURCES ${CARMEN_RTL_SOURCES}
    TOP_MODULE carmen_core
    PREFIX Vcarmen_${name}
    VERILATOR_ARGS ${CARMEN_VERILATOR_ARGS} -f ${_vc} -GWeightRam=${_ram_code}
    OPT_FAST ${CARMEN_VERILATED_OPT} ${CARMEN_VERILATED_FLAGS}
    OPT_SLOW -O1 ${CARMEN_VERILATED_FLAGS}
    OPT_GLOBAL -O2 ${CARMEN_VERILATOR_RUNTIME_FLAGS})
  verilate(carmen_rtl_models
    SOURCES ${CARMEN_RTL_SOURCES}
    TOP_MODULE carmen_core
    PREFIX Vcarmen_speed_${name}
    VERILATOR_ARGS ${CARMEN_VERILATOR_SPEED_ARGS} -f ${_vc} -GWeightRam=${_ram_code}
    OPT_FAST ${CARMEN_VERILATED_OPT} ${CARMEN_VERILATED_FLAGS}
    OPT_SLOW -O1 ${CARMEN_VERILATED_FLAGS}
    OPT_GLOBAL -O2 ${CARMEN_VERILATOR_RUNTIME_FLAGS})
  foreach(_prefix Vcarmen_${name} Vcarmen_speed_${name})
    list(APPEND CARMEN_RTL_VERILATED
      ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/carmen_rtl_models.dir/${_prefix}.dir/${_prefix}_copy.cmake)
  endforeach()
  string(MAKE_C_IDENTIFIER ${name} _id)
  string(APPEND CARMEN_RTL_CONFIG_INCLUDES
    "#include \"Vcarmen_${name}.h\"\n#include \"Vcarmen_speed_${name}.h\"\n")
  string(APPEND CARMEN_RTL_CONFIG_STRUCTS
    "struct Config_${_id} {\n"
    "  using Model = Vcarmen_${name};\n"
    "  static constexpr const char* kName = \"${name}\";\n"
    "  static constexpr const char* kDir = \"${_dir}\";\n"
    "  static constexpr const char* kAltDir = \"${_dir}_alt\";\n"
    "  static constexpr const char* kVectors = \"${_dir}.vectors\";\n"
    "  static constexpr long kStallFrames = ${stall_frames};\n"
    "  /// weights only through the load port (SPRAM: no image initialises it)\n"
    "  static constexpr bool kWeightsByPort = ${_by_port};\n"
    "  /// FST tracing compiled in (CARMEN_FST=1 writes a waveform)\n"
    "  static constexpr bool kTraces = true;\n"
    "};\n"
    "/// the same configuration's speed model (no assertions, no tracing)\n"
    "struct SpeedConfig_${_id} : Config_${_id} {\n"
    "  using Model = Vcarmen_speed_${name};\n"
    "  static constexpr bool kTraces = false;\n"
    "};\n")
  list(APPEND CARMEN_RTL_CONFIG_LIST Config_${_id})
  list(APPEND CARMEN_RTL_SPEED_CONFIG_LIST SpeedConfig_${_id})
  # Lint: the core with exactly these parameters, -Wall clean.
  add_test(NAME rtl_lint_${name}
    COMMAND verilator --lint-only -Wall -f ${_vc} -GWeightRam=${_ram_code} --top-module carmen_core
            -I${CARMEN_RTL_DIR} ${CARMEN_RTL_SOURCES})
  set_tests_properties(rtl_lint_${name} PROPERTIES LABELS lint)
endmacro()

# Two lane counts of the shipped precision, the 16-bit exact one, two that exercise the other
# sigmoids, narrowing modes, a layer-2 bubble (54 lanes: G = 4 < MacDepth + ActDepth) and
# padding neurons (20 lanes: 220 = 216 + 4), and the two iCE40 UP5K builds that
# scripts/hardware_report.sh synthesises: 4 lanes with an SPRAM each at the default precision,
# and 8 lanes with an SPRAM a pair at the UP5K precision (8-bit w1). The bit-exact bench runs
# 10,000 frames on each; the random-stall bench 10,000 on the first two, fewer on the rest to
# keep the run short.
set(_default ${PROJECT_SOURCE_DIR}/configs/precision/default.yaml)
carmen_rtl_config(default_l8 ${_default} 8 10000 banks)
carmen_rtl_config(p16_l12 ${CMAKE_CURRENT_SOURCE_DIR}/configs/precision16.yaml 12 10000 banks)
carmen_rtl_config(default_l27 ${_default} 27 2000 banks)
carmen_rtl_config(interp_l54 ${CMAKE_CURRENT_SOURCE_DIR}/configs/interp_modes.yaml 54 2000 banks)
carmen_rtl_config(plan_l20 ${CMAKE_CURRENT_SOURCE_DIR}/configs/plan_modes.yaml 20 2000 banks)
carmen_rtl_config(up5k_l4 ${_default} 4 2000 spram)
carmen_rtl_config(up5k_l8 ${PROJECT_SOURCE_DIR}/configs/precision/up5k.yaml 8 2000 spram_pairs)

set_target_properties(carmen_rtl_models PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES
  $<TARGET_PROPERTY:carmen_rtl_models,INTERFACE_INCLUDE_DIRECTORIES>)

list(JOIN CARMEN_RTL_CONFIG_LIST ", " _types)
list(JOIN CARMEN_RTL_SPEED_CONFIG_LIST ", " _speed_types)
file(GENERATE OUTPUT ${CARMEN_RTL_NETS}/rtl_configs.h CONTENT
"// Generated by testbench/CMakeLists.txt: the verilated carmen_core configurations.
#pragma once
#include <gtest/gtest.h>
${CARMEN_RTL_CONFIG_INCLUDES}
namespace carmen::testbench {
${CARMEN_RTL_CONFIG_STRUCTS}
using Configs = ::testing::Types<${_types}>;
using SpeedConfigs = ::testing::Types<${_speed_types}>;
}  // namespace carmen::testbench
")

add_custom_target(carmen_rtl_vectors DEPENDS ${CARMEN_RTL_VECTORS})
add_dependencies(test_rtl_core carmen_rtl_vectors)
gtest_discover_tests(test_rtl_core DISCOVERY_TIMEOUT 60 PROPERTIES LABELS rtl)

# The long stress benches (label long, not in the default run: ctest --test-dir build -L long):
# 100,000 stress frames bit-exact, and 100,000 with random stalls, reloads and resets, on every
# configuration; one ctest test each, so that ctest -j runs them side by side.
carmen_rtl_bench(test_rtl_stress tests/test_rtl_stress.cpp carmen::tb_stress GTest::gtest_main)
gtest_discover_tests(test_rtl_stress DISCOVERY_TIMEOUT 60 PROPERTIES LABELS long TIMEOUT 7200)

# The UP5K top (carmen_ice40_top) with each UP5K configuration's parameters: the device builds
# of scripts/hardware_report.py, weights in as bytes on the shared bus. One model and one bench
# executable (test_rtl_ice40_top_<name>, tests named <name>.Ice40Top.*) a configuration.
foreach(_cfg up5k_l4 up5k_l8)
  if(NOT (CARMEN_RTL_ONLY STREQUAL "" OR "${_cfg}" IN_LIST CARMEN_RTL_ONLY))
    continue()
  endif()
  set(_model carmen_rtl_ice40_model_${_cfg})
  set(_ram ${CARMEN_RTL_RAM_CODE_${_cfg}})
  add_library(${_model} STATIC)
  target_link_libraries(${_model} PRIVATE carmen::codegen)
  verilate(${_model}
    SOURCES ${CARMEN_RTL_SOURCES}
    TOP_MODULE carmen_ice40_top
    PREFIX Vcarmen_ice40_top_${_cfg}
    VERILATOR_ARGS ${CARMEN_VERILATOR_ARGS} -f ${CARMEN_RTL_NETS}/${_cfg}.vc -GWeightRam=${_ram}
    OPT_FAST ${CARMEN_VERILATED_OPT} ${CARMEN_VERILATED_FLAGS}
    OPT_SLOW -O1 ${CARMEN_VERILATED_FLAGS}
    OPT_GLOBAL -O2 ${CARMEN_VERILATOR_RUNTIME_FLAGS})
  set_target_properties(${_model} PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES
    $<TARGET_PROPERTY:${_model},INTERFACE_INCLUDE_DIRECTORIES>)
  add_dependencies(${_model} carmen_rtl_verilate)
  set(_test test_rtl_ice40_top_${_cfg})
  add_executable(${_test} tests/test_rtl_ice40_top.cpp tests/core_bench.cpp)
  target_link_libraries(${_test} PRIVATE ${_model} carmen::quant carmen::tb_driver
    GTest::gtest_main carmen::warnings)
  target_include_directories(${_test} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_include_directories(${_test} SYSTEM PRIVATE ${PROJECT_SOURCE_DIR}/hls/include)
  target_compile_definitions(${_test} PRIVATE CARMEN_ICE40_DIR="${CARMEN_RTL_NETS}/${_cfg}"
    CARMEN_ICE40_MODEL=Vcarmen_ice40_top_${_cfg}
    CARMEN_ICE40_HEADER="Vcarmen_ice40_top_${_cfg}.h")
  list(APPEND CARMEN_RTL_VERILATED ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/${_model}.dir/Vcarmen_ice40_top_${_cfg}.dir/Vcarmen_ice40_top_${_cfg}_copy.cmake)
  gtest_discover_tests(${_test} DISCOVERY_TIMEOUT 60 TEST_PREFIX ${_cfg}. PROPERTIES LABELS rtl)
  add_test(NAME rtl_lint_ice40_top_${_cfg}
    COMMAND verilator --lint-only -Wall -f ${CARMEN_RTL_NETS}/${_cfg}.vc -GWeightRam=${_ram}
            --top-module carmen_ice40_top -I${CARMEN_RTL_DIR} ${CARMEN_RTL_SOURCES})
  set_tests_properties(rtl_lint_ice40_top_${_cfg} PROPERTIES LABELS lint)
endforeach()

# Synthesis checks (label synth, not in the default run: ctest --test-dir build -L synth): both
# UP5K builds placed and routed, fitting the device with every MAC in a DSP, the weights in
# SPRAM and at least the 150 Hz loop rate at nextpnr's Fmax (about 1.5 and 6 minutes); the
# 8-lane Xilinx synthesis with every MAC in a DSP48E1 (about 5 minutes).
# scripts/hardware_report.sh writes the full report.
find_program(CARMEN_YOSYS yosys)
find_program(CARMEN_NEXTPNR nextpnr-ice40)
if(CARMEN_YOSYS AND CARMEN_NEXTPNR)
  foreach(_cfg up5k_l4 up5k_l8 xc7_l8)
    add_test(NAME synth_${_cfg}
      COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/hardware_report.py
              --build ${PROJECT_BINARY_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/synth_check/${_cfg}
              --only ${_cfg} --check)
    set_tests_properties(synth_${_cfg} PROPERTIES LABELS synth TIMEOUT 900)
  endforeach()
endif()

# Every manifest-parameterised verilation, and the file lists it writes (see the top).
add_custom_target(carmen_rtl_verilate DEPENDS ${CARMEN_RTL_VERILATED})
add_dependencies(carmen_rtl_models carmen_rtl_verilate)

# The package's narrowing functions against quant::convert, every mode.
add_library(carmen_rtl_narrow_model STATIC)
target_link_libraries(carmen_rtl_narrow_model PRIVATE carmen::codegen)
verilate(carmen_rtl_narrow_model
  SOURCES ${CARMEN_RTL_DIR}/carmen_pkg.sv ${CMAKE_CURRENT_SOURCE_DIR}/sv/carmen_narrow_tb.sv
  TOP_MODULE carmen_narrow_tb
  PREFIX Vcarmen_narrow_tb
  VERILATOR_ARGS -O3 --x-assign fast --x-initial fast --output-split 0 -I${CARMEN_RTL_DIR}
  OPT_FAST -O2)
set_target_properties(carmen_rtl_narrow_model PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES
  $<TARGET_PROPERTY:carmen_rtl_narrow_model,INTERFACE_INCLUDE_DIRECTORIES>)
add_executable(test_rtl_narrow tests/test_rtl_narrow.cpp)
target_link_libraries(test_rtl_narrow PRIVATE carmen_rtl_narrow_model carmen::quant
  GTest::gtest_main carmen::warnings)
gtest_discover_tests(test_rtl_narrow DISCOVERY_TIMEOUT 60 PROPERTIES LABELS rtl)

add_test(NAME rtl_lint_defaults
  COMMAND verilator --lint-only -Wall -F ${CARMEN_RTL_DIR}/files.f --top-module carmen_core)
set_tests_properties(rtl_lint_defaults PROPERTIES LABELS lint)
