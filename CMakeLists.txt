cmake_minimum_required(VERSION 3.25)
project(viwid VERSION 0.1.0 LANGUAGES CXX C
        DESCRIPTION "WiFi bearing + odometry fixed-lag SLAM daemon")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VIWID_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(VIWID_BUILD_TESTS "Build the unit and integration tests" ON)
option(VIWID_BUILD_BENCHMARKS "Build the benchmark targets (not run by ctest)" ON)
include(cmake/sanitizers.cmake)

include(GNUInstallDirs)
# Install components: runtime (binaries, unit, configuration, docs; the default
# for install() rules that name none), dev (client library, headers, CMake
# package config), python (the Python client).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME runtime)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(gflags REQUIRED)
find_package(glog REQUIRED)
find_package(cppzmq REQUIRED)
find_package(Protobuf REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# libzip: Debian 12's CMake config references tools of other packages; pkg-config is reliable.
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
# libpcap: the tool's import of nexmon_csi captures (viwid import --nexmon-pcap).
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
if(VIWID_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()
if(VIWID_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Warnings for the project's own code; generated protobuf code is exempt.
add_library(viwid_warnings INTERFACE)
target_compile_options(viwid_warnings INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${VIWID_WERROR}>:-Werror>)

add_subdirectory(proto)
add_subdirectory(csi_frontend)
add_subdirectory(estimator)
add_subdirectory(clients)
add_subdirectory(daemon)
# The systemd unit, default configuration and docs; the Debian package.
include(deploy/install.cmake)
include(deploy/cpack.cmake)
if(VIWID_BUILD_TESTS)
  add_subdirectory(test)
endif()
