# libFuzzer targets, one per parser of untrusted bytes (VIWID_FUZZ=ON, clang;
# see cmake/sanitizers.cmake and docs/DEVELOPING.md "Reliability builds").
#
# ctest runs each for VIWID_FUZZ_SECONDS (label "fuzz") from the generated
# seed corpus (build: test/fuzz/corpus/<name>, new finds are added there) and
# the checked-in inputs of test/fuzz/corpus/<name> (past crashes: regressions).
# A crash, leak, UB report or a 10 s hang fails the test; the input is saved
# in test/fuzz/artifacts/ of the build tree.

set(VIWID_FUZZ_CORPUS ${CMAKE_CURRENT_BINARY_DIR}/corpus)
set(VIWID_FUZZ_ARTIFACTS ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
file(MAKE_DIRECTORY ${VIWID_FUZZ_ARTIFACTS})

# The seed corpus, written at build time by the project's own writers.
add_executable(fuzz_seeds fuzz_seeds.cc)
target_include_directories(fuzz_seeds PRIVATE ${CMAKE_SOURCE_DIR}/test/clients)
target_link_libraries(fuzz_seeds PRIVATE viwid_daemon_sim_feed viwid_tool_formats PkgConfig::LIBZIP
                      PkgConfig::PCAP viwid_warnings)
add_custom_command(
  OUTPUT ${VIWID_FUZZ_CORPUS}/.generated
  COMMAND fuzz_seeds ${VIWID_FUZZ_CORPUS}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/deploy/viwidd.textproto
          ${VIWID_FUZZ_CORPUS}/config/viwidd.textproto
  COMMAND ${CMAKE_COMMAND} -E touch ${VIWID_FUZZ_CORPUS}/.generated
  DEPENDS fuzz_seeds ${CMAKE_SOURCE_DIR}/deploy/viwidd.textproto
  COMMENT "Generating the fuzz seed corpus"
  VERBATIM)
add_custom_target(viwid_fuzz_corpus ALL DEPENDS ${VIWID_FUZZ_CORPUS}/.generated)

# Builds every fuzzer and the corpus, nothing else.
add_custom_target(viwid_fuzzers)
add_dependencies(viwid_fuzzers viwid_fuzz_corpus)

# viwid_fuzz_target(NAME LIBRARIES...): fuzz_NAME from fuzz_NAME.cc, and its test.
function(viwid_fuzz_target name)
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} viwid_warnings)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(viwid_fuzzers fuzz_${name})
  set(dirs ${VIWID_FUZZ_CORPUS}/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    list(APPEND dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  add_test(NAME fuzz_${name}
           COMMAND fuzz_${name} -max_total_time=${VIWID_FUZZ_SECONDS} -timeout=10
                   -rss_limit_mb=2048 -print_final_stats=1
                   -artifact_prefix=${VIWID_FUZZ_ARTIFACTS}/${name}- ${dirs})
  math(EXPR timeout "${VIWID_FUZZ_SECONDS} + 300")
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT ${timeout})
endfunction()

viwid_fuzz_target(envelope viwid_daemon viwid_io glog::glog)
viwid_fuzz_target(pipeline viwid_daemon viwid_io glog::glog)
viwid_fuzz_target(recording viwid_io)
viwid_fuzz_target(config viwid_daemon viwid_io glog::glog)
viwid_fuzz_target(map_file viwid_daemon viwid_io glog::glog ZLIB::ZLIB)
viwid_fuzz_target(tum viwid_tool_formats)
viwid_fuzz_target(bearings_csv viwid_tool_formats)
viwid_fuzz_target(ap_csv viwid_tool_formats)
viwid_fuzz_target(npy viwid_tool_formats)
viwid_fuzz_target(npz_csi viwid_tool_formats PkgConfig::LIBZIP)
viwid_fuzz_target(nexmon viwid_tool_formats)
