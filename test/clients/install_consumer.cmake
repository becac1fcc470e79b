# Installs viwid's "dev" component into a temporary prefix, then configures,
# builds and runs test/clients/consumer against it with find_package(viwid).
#   cmake -DBUILD_DIR=... -DCONSUMER_DIR=... -DWORK_DIR=... -P install_consumer.cmake
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix --component dev)
if(NOT EXISTS ${WORK_DIR}/prefix/lib/cmake/viwid/viwidConfig.cmake
   AND NOT EXISTS ${WORK_DIR}/prefix/lib/x86_64-linux-gnu/cmake/viwid/viwidConfig.cmake)
  message(FATAL_ERROR "viwidConfig.cmake was not installed")
endif()
run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/build
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build -j2)
run(${WORK_DIR}/build/consumer ${WORK_DIR}/run)
file(REMOVE_RECURSE ${WORK_DIR})
