# host/fuzz/: libFuzzer targets, one per reader of outside data (docs/reliability.md, Fuzzing).
#
# The project is built with GCC and libFuzzer needs clang, so this file is read in two trees:
# - in the main tree it configures the whole project again with clang++ as an ExternalProject
#   (${CMAKE_CURRENT_BINARY_DIR}/clang: ASan, UBSan and libFuzzer's coverage on every library,
#   Eigen's assertions on), builds only the fuzz targets there, into ${CMAKE_CURRENT_BINARY_DIR}/
#   bin, and adds one test per target (label fuzz, in the default run): a few seconds of
#   fuzzing over its committed corpus (scripts/fuzz.sh --smoke);
# - in that clang tree (CARMEN_FUZZ_TREE) it defines the targets.
# Without clang++ and its libFuzzer runtime both are left out, with a message.

# fuzz_<name> reads what fuzz_<name>.cpp says (rom_<ext>: fuzz_rom.cpp for that ROM format);
# corpus/<name>/ holds its seeds, dict/<name>.dict its dictionary if it has one.
set(CARMEN_FUZZ_TARGETS scenario evaluation qstudy run precision devices dataset weights manifest
  rom_mem rom_coe rom_mif rom_bin vectors shard)

if(CARMEN_FUZZ_TREE)
  add_library(carmen_fuzz_common STATIC fuzz.cpp)
  target_link_libraries(carmen_fuzz_common PUBLIC carmen::host PRIVATE carmen::warnings)
  target_compile_definitions(carmen_fuzz_common PUBLIC
    CARMEN_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
    CARMEN_FUZZ_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
  add_custom_target(carmen_fuzzers)
  foreach(name IN LISTS CARMEN_FUZZ_TARGETS)
    if(name MATCHES "^rom_(.)(.*)$")
      string(TOUPPER ${CMAKE_MATCH_1} _first)
      add_executable(fuzz_${name} fuzz_rom.cpp)
      target_compile_definitions(fuzz_${name} PRIVATE
        CARMEN_FUZZ_ROM_FORMAT=k${_first}${CMAKE_MATCH_2})
    else()
      add_executable(fuzz_${name} fuzz_${name}.cpp)
    endif()
    target_link_libraries(fuzz_${name} PRIVATE carmen_fuzz_common carmen::warnings)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CARMEN_FUZZ_BIN_DIR})
    add_dependencies(carmen_fuzzers fuzz_${name})
  endforeach()
  return()
endif()

find_program(CARMEN_CLANGXX NAMES clang++ clang++-14)
if(CARMEN_CLANGXX)
  set(_probe ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer_probe.cpp)
  file(WRITE ${_probe} "#include <cstddef>\n#include <cstdint>\nextern \"C\" int "
    "LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND ${CARMEN_CLANGXX} -fsanitize=fuzzer,address,undefined ${_probe}
                          -o ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer_probe
                  RESULT_VARIABLE _probe_result OUTPUT_QUIET ERROR_QUIET)
endif()
if(NOT CARMEN_CLANGXX OR NOT _probe_result EQUAL 0)
  message(STATUS "fuzz: no clang++ with libFuzzer (Debian: clang, libclang-rt-14-dev), "
                 "fuzz targets skipped")
  return()
endif()

include(ExternalProject)
set(CARMEN_FUZZ_BIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/bin)
set(_fuzz_flags "-O1 -fno-omit-frame-pointer -fsanitize=address,undefined"
  "-fno-sanitize-recover=undefined -fsanitize=fuzzer-no-link -Wno-unknown-warning-option")
list(JOIN _fuzz_flags " " _fuzz_flags)
if(CMAKE_GENERATOR MATCHES "Make")
  set(_fuzz_build $(MAKE) -C <BINARY_DIR> carmen_fuzzers)  # shares the outer make's -j
else()
  set(_fuzz_build ${CMAKE_COMMAND} --build <BINARY_DIR> --target carmen_fuzzers)
endif()
ExternalProject_Add(carmen_fuzz
  SOURCE_DIR ${PROJECT_SOURCE_DIR}
  BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR}/clang
  CMAKE_ARGS -DCMAKE_CXX_COMPILER=${CARMEN_CLANGXX} -DCMAKE_BUILD_TYPE=Debug
             -DCMAKE_CXX_FLAGS=${_fuzz_flags} -DCARMEN_NATIVE=OFF
             -DCMAKE_DISABLE_FIND_PACKAGE_verilator=ON
             -DCARMEN_FUZZ_TREE=ON -DCARMEN_FUZZ_BIN_DIR=${CARMEN_FUZZ_BIN_DIR}
  BUILD_COMMAND ${_fuzz_build}
  BUILD_ALWAYS ON
  INSTALL_COMMAND "")

foreach(name IN LISTS CARMEN_FUZZ_TARGETS)
  add_test(NAME fuzz_${name}
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh --build ${PROJECT_BINARY_DIR} --smoke
            ${name})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 300)
endforeach()
