# host/: the carmen command line and its library (configs, datasets, FITS, pipelines).

# The embedded default scenario, compiled in from configs/default.yaml.
set(CARMEN_DEFAULT_CONFIG ${PROJECT_SOURCE_DIR}/configs/default.yaml)
set(CARMEN_EMBED_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_default_config.h)
add_custom_command(
  OUTPUT ${CARMEN_EMBED_HEADER}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${CARMEN_DEFAULT_CONFIG} -DOUTPUT=${CARMEN_EMBED_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${CARMEN_DEFAULT_CONFIG} ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Embedding configs/default.yaml")

add_library(carmen_host
  src/config.cpp
  src/dataset.cpp
  src/evaluate.cpp
  src/fits.cpp
  src/quantize.cpp
  src/qstudy.cpp
  src/simulate.cpp
  src/train.cpp
  ${CARMEN_EMBED_HEADER})
add_library(carmen::host ALIAS carmen_host)
target_include_directories(carmen_host
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(carmen_host
  PUBLIC carmen::sim carmen::recon carmen::quant nlohmann_json::nlohmann_json
  PRIVATE carmen::hls yaml-cpp PkgConfig::CFITSIO Threads::Threads carmen::warnings)
# The revision the build was configured from (what generated artefacts record).
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE CARMEN_SOURCE_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE git_result ERROR_QUIET)
if(NOT git_result EQUAL 0)
  set(CARMEN_SOURCE_REVISION "unknown")
endif()
target_compile_definitions(carmen_host PRIVATE CARMEN_VERSION="${PROJECT_VERSION}"
  CARMEN_SOURCE_REVISION="${CARMEN_SOURCE_REVISION}")

add_executable(carmen src/main.cpp)
target_link_libraries(carmen PRIVATE carmen::host CLI11::CLI11 carmen::warnings)
target_compile_definitions(carmen PRIVATE CARMEN_VERSION="${PROJECT_VERSION}"
  CARMEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

carmen_add_gtest(test_host
  SOURCES tests/test_config.cpp tests/test_dataset.cpp tests/test_cli.cpp tests/test_fits.cpp
    tests/test_evaluate.cpp tests/test_quantize.cpp tests/test_qstudy.cpp
  LIBS carmen::host PkgConfig::CFITSIO)
target_compile_definitions(test_host PRIVATE
  CARMEN_EXE="$<TARGET_FILE:carmen>"
  CARMEN_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
add_dependencies(test_host carmen)

# Benchmarks (not tests: throughput figures never gate a test run on a noisy machine).
add_executable(bench_sim bench/bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE carmen::host benchmark::benchmark carmen::warnings)
target_compile_definitions(bench_sim PRIVATE CARMEN_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")

add_executable(bench_recon bench/bench_recon.cpp)
target_link_libraries(bench_recon PRIVATE carmen::host benchmark::benchmark carmen::warnings)
target_compile_definitions(bench_recon PRIVATE CARMEN_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")

add_executable(bench_train bench/bench_train.cpp)
target_link_libraries(bench_train PRIVATE carmen::recon carmen::warnings)
