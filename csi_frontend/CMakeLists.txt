# viwid_csi: CSI -> bearings (array geometry, subcarrier tables, calibration,
# input checks, PCAB and the 2D-FFT / MUSIC baselines). Plain C++/Eigen, FFTW
# for the 2D-FFT baseline's delay axis.
add_library(viwid_csi STATIC
  src/array_geometry.cc
  src/array_presets.cc
  src/azimuth_search.cc
  src/bearing_estimator.cc
  src/calibration.cc
  src/calibration_estimate.cc
  src/fft2d.cc
  src/frontend.cc
  src/hermitian_eigen.cc
  src/layout_detect.cc
  src/music.cc
  src/packet_check.cc
  src/pcab.cc
  src/subcarriers.cc
  src/types.cc)
target_include_directories(viwid_csi PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(viwid_csi PUBLIC Eigen3::Eigen PRIVATE viwid_warnings PkgConfig::FFTW3)
