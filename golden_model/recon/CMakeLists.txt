# carmen::recon - reconstructors: linear MMSE (Learn & Apply, carmen_linear) and the CARMEN MLP.
add_library(carmen_recon
  src/linear.cpp
  src/ls.cpp
  src/mlp.cpp)
add_library(carmen::recon ALIAS carmen_recon)
target_include_directories(carmen_recon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(carmen_recon PUBLIC carmen::sim PRIVATE Threads::Threads carmen::warnings)

carmen_add_gtest(test_recon
  SOURCES tests/test_mlp.cpp tests/test_linear.cpp tests/test_ls.cpp
  LIBS carmen::recon)
