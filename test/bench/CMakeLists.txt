# Benchmarks: Google Benchmark targets and bench tools, one folder per area.
# Built with the project, never run by ctest (speed is measured, not asserted).
foreach(area csi_frontend estimator daemon soak)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
