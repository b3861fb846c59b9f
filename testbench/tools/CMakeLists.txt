# testbench/tools: the benches' network writer (make_rtl_test_net.cpp: random weights with the
# scaling of a trained CARMEN, biases and offsets, and output rows strong enough to saturate),
# used by both the HLS C-simulation benches and the RTL benches. Added before either, so that
# the HLS benches build without Verilator.
add_executable(carmen_rtl_make_net make_rtl_test_net.cpp)
target_link_libraries(carmen_rtl_make_net PRIVATE carmen::recon carmen::warnings)
