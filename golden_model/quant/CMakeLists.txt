# carmen::quant - fixed-point formats and the bit-accurate integer reference of the hardware
# arithmetic (plain integers; shares no code with hls/).
add_library(carmen_quant src/fixed.cpp src/network.cpp src/rom.cpp)
add_library(carmen::quant ALIAS carmen_quant)
target_include_directories(carmen_quant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(carmen_quant PUBLIC carmen::recon PRIVATE carmen::warnings)

carmen_add_gtest(test_quant SOURCES tests/test_fixed.cpp tests/test_network.cpp tests/test_rom.cpp
  LIBS carmen::quant)
