# Tests per area (GoogleTest, discovered by CTest) and benchmarks (separate
# targets; the test command never runs them).
include(GoogleTest)
foreach(area io csi_frontend estimator sim daemon clients deploy)
  # The deploy tests (unit, strace sandbox, .deb) check the packaging, not
  # memory safety, and cannot run under a sanitizer (LeakSanitizer cannot run
  # under strace's ptrace): the sanitizer builds do not build them.
  if(area STREQUAL "deploy" AND VIWID_SANITIZE)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
# libFuzzer targets (VIWID_FUZZ=ON): they use the daemon tests' simulated feed.
if(VIWID_FUZZ)
  add_subdirectory(fuzz)
endif()
if(VIWID_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
