# testbench/hls: the HLS kernel in C simulation against the golden integer reference, with or
# without Verilator. At build time a CARMEN-shaped network is written (carmen_rtl_make_net,
# testbench/tools) and quantised by the carmen executable for each configuration below; each
# configuration's bench is this directory's test source compiled against that configuration's
# generated carmen_net.h (C++14, -Werror: what an HLS flow compiles).
set(net_json ${CMAKE_CURRENT_BINARY_DIR}/test_net.json)
add_custom_command(OUTPUT ${net_json}
  COMMAND carmen_rtl_make_net ${net_json} 7
  DEPENDS carmen_rtl_make_net
  COMMENT "Writing the bench's CARMEN-shaped network")

# carmen_hls_csim(<name> <precision file> <lanes>)
function(carmen_hls_csim name precision lanes)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/net_${name})
  add_custom_command(OUTPUT ${dir}/carmen_net.h ${dir}/manifest.json
    COMMAND carmen quantize --weights ${net_json} --precision ${precision} --lanes ${lanes}
            --out ${dir} > /dev/null
    DEPENDS carmen ${net_json} ${precision}
    COMMENT "Quantising the bench network: ${name}")
  add_custom_command(OUTPUT ${dir}.vectors
    COMMAND carmen vectors --net ${dir} --frames 300 --seed 17 --out ${dir}.vectors > /dev/null
    DEPENDS carmen ${dir}/manifest.json
    COMMENT "Test vectors of the bench network: ${name}")
  add_custom_target(carmen_net_${name} DEPENDS ${dir}/carmen_net.h ${dir}.vectors)
  set(target test_hls_csim_${name})
  carmen_add_gtest(${target} SOURCES test_hls_csim.cpp LIBS carmen::hls carmen::quant)
  add_dependencies(${target} carmen_net_${name})
  target_include_directories(${target} PRIVATE ${dir})
  target_compile_definitions(${target} PRIVATE CARMEN_NET_DIR="${dir}"
    CARMEN_NET_VECTORS="${dir}.vectors")
  target_compile_options(${target} PRIVATE -Werror)
  # The long stress bench (label long): the synthesis top and layer 1 on 100,000 stress frames.
  # ctest names it after the configuration (HlsStress.<test>/<name>).
  set(stress test_hls_stress_${name})
  add_executable(${stress} test_hls_stress.cpp ${PROJECT_SOURCE_DIR}/hls/src/carmen_top.cpp)
  target_link_libraries(${stress} PRIVATE carmen::hls carmen::quant carmen::tb_stress
    GTest::gtest_main carmen::warnings)
  gtest_discover_tests(${stress} TEST_SUFFIX /${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS long)
  add_dependencies(${stress} carmen_net_${name})
  target_include_directories(${stress} PRIVATE ${dir})
  target_compile_definitions(${stress} PRIVATE CARMEN_NET_DIR="${dir}")
  target_compile_options(${stress} PRIVATE -Werror)
endfunction()

carmen_hls_csim(default_l8 ${PROJECT_SOURCE_DIR}/configs/precision/default.yaml 8)
carmen_hls_csim(default_l27 ${PROJECT_SOURCE_DIR}/configs/precision/default.yaml 27)
carmen_hls_csim(interp16_l12 ${CMAKE_CURRENT_SOURCE_DIR}/interp16.yaml 12)
carmen_hls_csim(plan_narrow_l216 ${CMAKE_CURRENT_SOURCE_DIR}/plan_narrow.yaml 216)

# The kernel as an HLS flow compiles it: C++14, hls/'s headers and one generated configuration.
carmen_add_gtest(test_hls_kernel_cxx14
  SOURCES test_hls_kernel_cxx14.cpp ${PROJECT_SOURCE_DIR}/hls/src/carmen_top.cpp LIBS carmen::hls)
add_dependencies(test_hls_kernel_cxx14 carmen_net_default_l8)
target_include_directories(test_hls_kernel_cxx14 PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/net_default_l8)
set_target_properties(test_hls_kernel_cxx14 PROPERTIES
  CXX_STANDARD 14 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(test_hls_kernel_cxx14 PRIVATE -Werror)

# Benchmark (not a test): C-simulation frames per second of the top, default formats, 8 lanes.
add_executable(bench_hls_csim bench_hls_csim.cpp)
add_dependencies(bench_hls_csim carmen_net_default_l8)
target_include_directories(bench_hls_csim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/net_default_l8)
target_link_libraries(bench_hls_csim PRIVATE carmen::hls benchmark::benchmark carmen::warnings
  carmen::codegen)
