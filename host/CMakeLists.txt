# host/: the carmen command line and its library (configs, datasets, FITS, pipelines).

# Files compiled into carmen (host/embed_files.cmake), so that a moved or installed carmen still
# has them: the configurations (the default scenario, `carmen run`'s default run and every file
# it reads, hwmodel's device table), the synthesis results the run's report and hwmodel cite, the
# plot scripts, and everything it builds the hls and rtl backends' models from (the RTL and its
# SPRAM model, the core driver, hls/'s headers and top, the model shims). Paths relative to the
# source tree, which is the name each keeps.
file(GLOB_RECURSE _config_files RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/configs/*.yaml)
file(GLOB _rtl_files RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/rtl/*.sv ${PROJECT_SOURCE_DIR}/rtl/*.svh)
file(GLOB_RECURSE _hls_files RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/hls/include/*.h)
file(GLOB _model_files RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/host/models/*)
set(CARMEN_EMBEDDED_FILES
  ${_config_files} docs/results/hardware.json scripts/plot_results.py scripts/plot_quantisation.py
  rtl/files.f ${_rtl_files} testbench/sv/SB_SPRAM256KA.sv testbench/include/carmen_tb/core_driver.h
  ${_hls_files} hls/src/carmen_top.cpp ${_model_files})
set(_embedded_deps "")
foreach(_f IN LISTS CARMEN_EMBEDDED_FILES)
  list(APPEND _embedded_deps ${PROJECT_SOURCE_DIR}/${_f})
endforeach()
set(CARMEN_EMBEDDED_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_files.cpp)
set(CARMEN_EMBEDDED_LIST ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_files.list)
list(JOIN CARMEN_EMBEDDED_FILES "\n" _embedded_lines)
file(CONFIGURE OUTPUT ${CARMEN_EMBEDDED_LIST} CONTENT "${_embedded_lines}\n")
add_custom_command(
  OUTPUT ${CARMEN_EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DLIST=${CARMEN_EMBEDDED_LIST}
          -DOUTPUT=${CARMEN_EMBEDDED_CPP} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  DEPENDS ${_embedded_deps} ${CARMEN_EMBEDDED_LIST} ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  COMMENT "Embedding the default scenario, the plot scripts and the model sources")

add_library(carmen_host
  src/backend.cpp
  src/config.cpp
  src/cosim.cpp
  src/dataset.cpp
  src/ensemble.cpp
  src/embedded_files.cpp
  src/errors.cpp
  src/evaluate.cpp
  src/evaluate_config.cpp
  src/exact_sum.cpp
  src/fits.cpp
  src/hwmodel.cpp
  src/merge.cpp
  src/model_cache.cpp
  src/montecarlo.cpp
  src/outputs.cpp
  src/plots.cpp
  src/process.cpp
  src/profile_prior.cpp
  src/progress.cpp
  src/quantize.cpp
  src/qstudy.cpp
  src/run.cpp
  src/run_config.cpp
  src/run_report.cpp
  src/shard.cpp
  src/simulate.cpp
  src/train.cpp
  src/yaml_section.cpp
  ${CARMEN_EMBEDDED_CPP})
add_library(carmen::host ALIAS carmen_host)
target_include_directories(carmen_host
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(carmen_host
  PUBLIC carmen::sim carmen::recon carmen::quant carmen::hls nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp PkgConfig::CFITSIO Threads::Threads ${CMAKE_DL_LIBS}
          carmen::warnings)
# The revision the build was configured from (what generated artefacts record).
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE CARMEN_SOURCE_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE git_result ERROR_QUIET)
if(NOT git_result EQUAL 0)
  set(CARMEN_SOURCE_REVISION "unknown")
endif()
# The rtl and hls backends compile their models with the sanitizers carmen is built with, and
# Verilator's code in them as the benches' (CARMEN_VERILATOR_RUNTIME_FLAGS, CARMEN_VERILATED_FLAGS).
list(JOIN CARMEN_SANITIZE_FLAGS " " _model_flags)
list(JOIN CARMEN_VERILATOR_RUNTIME_FLAGS " " _runtime_flags)
list(JOIN CARMEN_VERILATED_FLAGS " " _verilated_flags)
target_compile_definitions(carmen_host PRIVATE CARMEN_VERSION="${PROJECT_VERSION}"
  CARMEN_SOURCE_REVISION="${CARMEN_SOURCE_REVISION}" CARMEN_MODEL_FLAGS="${_model_flags}"
  CARMEN_VERILATOR_RUNTIME_FLAGS="${_runtime_flags}" CARMEN_VERILATED_FLAGS="${_verilated_flags}")
# The generated file is mostly string literals: no warnings of the project's own code apply.
set_source_files_properties(${CARMEN_EMBEDDED_CPP} PROPERTIES COMPILE_OPTIONS "-w")

add_executable(carmen src/main.cpp)
target_link_libraries(carmen PRIVATE carmen::host CLI11::CLI11 carmen::warnings)
target_compile_definitions(carmen PRIVATE CARMEN_VERSION="${PROJECT_VERSION}")

carmen_add_gtest(test_host
  SOURCES tests/test_config.cpp tests/test_dataset.cpp tests/test_cli.cpp tests/test_fits.cpp
    tests/test_evaluate.cpp tests/test_quantize.cpp tests/test_qstudy.cpp tests/test_montecarlo.cpp
    tests/test_hwmodel.cpp tests/test_reliability.cpp tests/test_determinism.cpp
    tests/test_profile_prior.cpp
  LIBS carmen::host PkgConfig::CFITSIO)
target_compile_definitions(test_host PRIVATE
  CARMEN_EXE="$<TARGET_FILE:carmen>"
  CARMEN_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
add_dependencies(test_host carmen)

# Shards and merge through the command line (and the Slurm and GNU parallel examples). The
# whole evaluations and studies, one run against N shards merged for N = 1, 2, 3, 7, take up to
# a minute each on a shared machine: labelled slow (ctest -L slow); the engine's slices, the
# datasets and the refusals run by default.
add_executable(test_shard tests/test_shard.cpp)
target_link_libraries(test_shard PRIVATE carmen::host GTest::gtest_main carmen::warnings)
set(_shard_slow "N/EvaluateShards.*:N/QstudyShards.*:SlurmArray.*:GnuParallel.*")
gtest_discover_tests(test_shard TEST_FILTER "-${_shard_slow}" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_shard TEST_FILTER "${_shard_slow}" DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS slow)
target_compile_definitions(test_shard PRIVATE
  CARMEN_EXE="$<TARGET_FILE:carmen>"
  CARMEN_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  CARMEN_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
add_dependencies(test_shard carmen)

# The backends on a network trained by the ctest fixture trained_net (host/tests/
# trained_net.cmake); the hls and rtl models are built once into the build tree's model cache,
# which every test shares (the builder's lock keeps parallel tests from building one twice).
set(CARMEN_TEST_NETS ${CMAKE_CURRENT_BINARY_DIR}/test_nets)
set(CARMEN_TEST_MODEL_CACHE ${CMAKE_CURRENT_BINARY_DIR}/test_nets/model_cache)
add_test(NAME trained_net
  COMMAND ${CMAKE_COMMAND} -DCARMEN=$<TARGET_FILE:carmen> -DCONFIGS=${PROJECT_SOURCE_DIR}/configs
          -DOUT=${CARMEN_TEST_NETS}/trained -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/trained_net.cmake)
set_tests_properties(trained_net PROPERTIES FIXTURES_SETUP trained_net)
add_executable(test_backends tests/test_backend.cpp tests/test_cosim.cpp
  tests/test_evaluate_hardware.cpp tests/test_run.cpp)
target_link_libraries(test_backends PRIVATE carmen::host carmen::hls PkgConfig::CFITSIO GTest::gtest_main
  carmen::warnings)
target_compile_definitions(test_backends PRIVATE
  CARMEN_EXE="$<TARGET_FILE:carmen>"
  CARMEN_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  CARMEN_TRAINED_NET="${CARMEN_TEST_NETS}/trained/net_l4"
  CARMEN_TEST_MODEL_CACHE="${CARMEN_TEST_MODEL_CACHE}"
  CARMEN_HAVE_VERILATOR=$<BOOL:${verilator_FOUND}>)
add_dependencies(test_backends carmen)
gtest_discover_tests(test_backends DISCOVERY_TIMEOUT 60 PROPERTIES
  FIXTURES_REQUIRED trained_net LABELS backend
  ENVIRONMENT CARMEN_MODEL_CACHE=${CARMEN_TEST_MODEL_CACHE})

# Benchmarks (not tests: throughput figures never gate a test run on a noisy machine).
add_executable(bench_sim bench/bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE carmen::host benchmark::benchmark carmen::warnings)
target_compile_definitions(bench_sim PRIVATE CARMEN_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")

add_executable(bench_recon bench/bench_recon.cpp)
target_link_libraries(bench_recon PRIVATE carmen::host benchmark::benchmark carmen::warnings)
target_compile_definitions(bench_recon PRIVATE CARMEN_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")

add_executable(bench_backends bench/bench_backends.cpp)
target_link_libraries(bench_backends PRIVATE carmen::host carmen::hls benchmark::benchmark
  carmen::warnings)
target_compile_definitions(bench_backends PRIVATE CARMEN_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")

add_executable(bench_train bench/bench_train.cpp)
target_link_libraries(bench_train PRIVATE carmen::recon carmen::warnings)

# libFuzzer targets of every reader of outside data, built with clang in a tree of their own.
add_subdirectory(fuzz)
