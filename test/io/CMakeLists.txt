# Tests of viwid_io (validators, configuration, endpoints, recordings, map
# files) and of the wire messages themselves. One executable, one file per unit.
add_executable(viwid_io_test
  config_test.cc
  curve_keys_test.cc
  interop_test.cc
  map_file_test.cc
  paths_test.cc
  recording_test.cc
  roundtrip_test.cc
  temp_dir_test.cc
  validate_test.cc)
target_link_libraries(viwid_io_test PRIVATE viwid_io viwid_warnings GTest::gtest_main)
# InteropTest only runs under io.PythonInterop below, which hands it the files.
gtest_discover_tests(viwid_io_test TEST_PREFIX "io." TEST_FILTER "-InteropTest.*"
                     DISCOVERY_TIMEOUT 60)

# Recordings across languages: Python with plain protobuf + zlib writes one the
# C++ reader accepts and reads one the C++ writer made. Debian's python3 (with
# python3-protobuf), not whatever python3 comes first on PATH.
if(EXISTS /usr/bin/python3)
  add_dependencies(viwid_io_test viwid_proto_python)
  add_test(NAME io.PythonInterop
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_interop.py
                   $<TARGET_FILE:viwid_io_test> ${VIWID_PYTHON_PROTO_DIR})
endif()
