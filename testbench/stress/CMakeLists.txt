# testbench/stress: the frames of the long stress benches (ctest label long) and the integer
# reference's answer for them (stress_frames.h), shared by the HLS C-simulation and the RTL
# stress benches. Added before either, so that the HLS benches build without Verilator.
add_library(carmen_tb_stress STATIC stress_frames.cpp)
add_library(carmen::tb_stress ALIAS carmen_tb_stress)
target_include_directories(carmen_tb_stress PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(carmen_tb_stress PUBLIC carmen::quant PRIVATE carmen::warnings)
