# carmen::sim - atmosphere, optics, wavefront sensors, Zernikes, PSF and metrics.
add_library(carmen_sim
  src/pupil.cpp
  src/atmosphere.cpp
  src/geometry.cpp
  src/shwfs.cpp
  src/shwfs_diffractive.cpp
  src/zernike.cpp
  src/psf.cpp
  src/simulator.cpp
  src/fftw_planner.cpp
  src/rng.cpp)
add_library(carmen::sim ALIAS carmen_sim)
target_include_directories(carmen_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# carmen::codegen is PUBLIC: everything that shares Eigen objects with this library must be
# compiled with the same vector ISA, or Eigen's alignment assumptions differ across the ABI.
target_link_libraries(carmen_sim
  PUBLIC Eigen3::Eigen carmen::codegen
  PRIVATE PkgConfig::FFTW3 carmen::warnings)
target_compile_options(carmen_sim PRIVATE -fno-math-errno)

carmen_add_gtest(test_sim
  SOURCES
    tests/test_pupil.cpp
    tests/test_rng.cpp
    tests/test_atmosphere.cpp
    tests/test_shwfs.cpp
    tests/test_shwfs_diffractive.cpp
    tests/test_zernike.cpp
    tests/test_psf.cpp
    tests/test_noll.cpp
  LIBS carmen::sim)
