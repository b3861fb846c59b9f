# carmen::quant - fixed-point formats and the bit-accurate integer reference of the hardware
# arithmetic (plain integers; shares no code with hls/), the data path's contract and what is
# generated from it (ROM images, the manifest, hls/'s configuration, the RTL's parameters).
add_library(carmen_quant src/artefacts.cpp src/batch.cpp src/contract.cpp src/fixed.cpp src/manifest.cpp
  src/network.cpp src/rom.cpp src/vectors.cpp)
add_library(carmen::quant ALIAS carmen_quant)
target_include_directories(carmen_quant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(carmen_quant PUBLIC carmen::recon PRIVATE carmen::warnings)

carmen_add_gtest(test_quant SOURCES tests/test_fixed.cpp tests/test_network.cpp tests/test_rom.cpp
  tests/test_contract.cpp tests/test_manifest.cpp LIBS carmen::quant)
target_compile_definitions(test_quant PRIVATE CARMEN_RTL_DIR="${PROJECT_SOURCE_DIR}/rtl")
