# hls/: the HLS C++ model of the CARMEN data path. Today: carmen::hls, the header-only
# arbitrary-precision types (carmen_hls/types.h picks the bit-accurate compat headers or, with
# CARMEN_HLS_VENDOR_HEADERS, the Vitis ones), their tests and a MAC benchmark.

add_library(carmen_hls INTERFACE)
add_library(carmen::hls ALIAS carmen_hls)
target_include_directories(carmen_hls INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Kernel code must stay C++14 (Vitis HLS); the headers are checked in both standards below.
target_compile_features(carmen_hls INTERFACE cxx_std_14)

# The same test source twice: as C++14 (what Vitis compiles) and as C++17 (the project's
# standard), both warning-free under -Werror. Suite names carry the standard (see the test).
foreach(std 14 17)
  set(target test_hls_ap_fixed_cxx${std})
  carmen_add_gtest(${target} SOURCES tests/test_ap_fixed.cpp LIBS carmen::hls)
  set_target_properties(${target} PROPERTIES
    CXX_STANDARD ${std} CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -Werror)
endforeach()

# Benchmark (not a test: throughput figures never gate a test run on a noisy machine).
add_executable(bench_hls_ap_fixed bench/bench_ap_fixed.cpp)
target_link_libraries(bench_hls_ap_fixed PRIVATE carmen::hls benchmark::benchmark
  carmen::warnings carmen::codegen)

# The cycle model, as C++14 (what the kernel is compiled as).
carmen_add_gtest(test_hls_latency SOURCES tests/test_latency.cpp LIBS carmen::hls)
set_target_properties(test_hls_latency PROPERTIES
  CXX_STANDARD 14 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(test_hls_latency PRIVATE -Werror)
