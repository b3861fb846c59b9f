# carmen::recon - reconstructors: linear MMSE (Learn & Apply, carmen_linear) and the CARMEN MLP,
# its weight file, the atomic whole-file writer every output goes through and the check every
# input file goes through.
add_library(carmen_recon
  src/atomic_file.cpp
  src/input_file.cpp
  src/linear.cpp
  src/ls.cpp
  src/mlp.cpp
  src/weights_file.cpp)
add_library(carmen::recon ALIAS carmen_recon)
# 512-bit vectors where the CPU has them: the single-frame kernel is bound by how fast the
# weights stream from L2 (GCC prefers 256-bit vectors on AVX-512 by default).
if(CARMEN_NATIVE)
  set_source_files_properties(src/mlp.cpp PROPERTIES COMPILE_OPTIONS -mprefer-vector-width=512)
endif()
target_include_directories(carmen_recon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(carmen_recon PUBLIC carmen::sim nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads carmen::warnings)

carmen_add_gtest(test_recon
  SOURCES tests/test_mlp.cpp tests/test_linear.cpp tests/test_ls.cpp tests/test_weights_file.cpp
  LIBS carmen::recon)
