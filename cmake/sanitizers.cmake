# Sanitizer and fuzzing builds (docs/DEVELOPING.md, "Reliability builds").
#
#   -DVIWID_SANITIZE=address,undefined   ASan + UBSan on every target; UB aborts
#                                        (-fno-sanitize-recover), so it fails a test
#   -DVIWID_SANITIZE=thread              TSan (the daemon's threaded tests)
#   -DVIWID_FUZZ=ON                      the libFuzzer targets of test/fuzz (clang
#                                        only); every target gets coverage
#                                        instrumentation so the fuzzers see into
#                                        the libraries
#
# The flags go on every target of the project, generated protobuf code
# included. Debian's libraries (protobuf, ZeroMQ, Ceres, gtest) are not
# instrumented: ASan still sees their heap (malloc is intercepted); TSan may
# report races inside them, see test/sanitizers/tsan.supp.
set(VIWID_SANITIZE "" CACHE STRING
    "Sanitizers for every target: address, undefined, address,undefined or thread (empty: none)")
option(VIWID_FUZZ "Build the libFuzzer targets of test/fuzz (needs clang)" OFF)
set(VIWID_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz target runs under ctest (label fuzz)")

if(VIWID_SANITIZE)
  string(REPLACE "," ";" _viwid_sanitizers "${VIWID_SANITIZE}")
  foreach(s ${_viwid_sanitizers})
    if(NOT s MATCHES "^(address|undefined|thread)$")
      message(FATAL_ERROR "VIWID_SANITIZE: unknown sanitizer '${s}' "
                          "(use address, undefined, address,undefined or thread)")
    endif()
  endforeach()
  if("thread" IN_LIST _viwid_sanitizers AND "address" IN_LIST _viwid_sanitizers)
    message(FATAL_ERROR "VIWID_SANITIZE: thread and address cannot be combined")
  endif()
  add_compile_options(-fsanitize=${VIWID_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${VIWID_SANITIZE})
  # Lets the few long-running tests shorten themselves under a sanitizer (the
  # code paths are what a sanitizer checks; the full-length runs are in the
  # normal suite). Each use says what it shortens.
  add_compile_definitions(VIWID_SANITIZED=1)
  message(STATUS "viwid: sanitizers ${VIWID_SANITIZE}")
endif()

if(VIWID_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VIWID_FUZZ=ON needs clang's libFuzzer (Debian: clang, libclang-rt-14-dev); "
                        "configure a fresh build directory with "
                        "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT VIWID_BUILD_TESTS)
    message(FATAL_ERROR "VIWID_FUZZ=ON needs VIWID_BUILD_TESTS=ON (ctest runs the fuzzers)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
