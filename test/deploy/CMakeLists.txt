# Deployment tests (label "deploy"): the systemd unit (verify, offline
# security score), the shipped configuration, viwidd's readiness and watchdog
# as systemd runs it, its system calls and file accesses against the unit's
# sandbox (under strace), and the Debian package (cpack, contents, extraction,
# and as root on a machine without viwid: dpkg -i / -r / -P).
find_program(VIWID_SYSTEMD_ANALYZE_EXE systemd-analyze)
find_program(VIWID_STRACE_EXE strace)

add_library(viwid_deploy_test_util STATIC deploy_util.cc notify_socket.cc strace_log.cc)
target_include_directories(viwid_deploy_test_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(viwid_deploy_test_util PUBLIC viwid_io PRIVATE viwid_warnings)
target_compile_definitions(viwid_deploy_test_util PRIVATE
  VIWIDD_PATH="$<TARGET_FILE:viwidd>"
  VIWID_TOOL_PATH="$<TARGET_FILE:viwid>"
  VIWID_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VIWID_BINARY_DIR="${PROJECT_BINARY_DIR}"
  VIWID_SYSTEMD_ANALYZE="$<$<BOOL:${VIWID_SYSTEMD_ANALYZE_EXE}>:${VIWID_SYSTEMD_ANALYZE_EXE}>"
  VIWID_STRACE="$<$<BOOL:${VIWID_STRACE_EXE}>:${VIWID_STRACE_EXE}>")

set(VIWID_DEPLOY_TESTS
  unit_file_test
  default_config_test
  service_notify_test
  sandbox_test
  install_test)
foreach(t ${VIWID_DEPLOY_TESTS})
  add_executable(deploy_${t} ${t}.cc)
  target_link_libraries(deploy_${t} PRIVATE viwid_deploy_test_util viwid_client viwid_io
                        viwid_proto GTest::gtest_main viwid_warnings)
  target_compile_definitions(deploy_${t} PRIVATE VIWID_CMAKE_COMMAND="${CMAKE_COMMAND}")
  add_dependencies(deploy_${t} viwidd viwid)
  gtest_discover_tests(deploy_${t} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS deploy TIMEOUT 120)
endforeach()

# The package: a fixture test builds it with cpack (a few seconds after a
# full build; cpack first builds the `preinstall` target, i.e. everything, so
# on a partly built tree it takes as long as that build), then the package
# tests read it.
set(VIWID_DEB_DIR ${PROJECT_BINARY_DIR}/deploy/package)
add_test(NAME deploy.package.cpack
  COMMAND ${CMAKE_CPACK_COMMAND} -G DEB -B ${VIWID_DEB_DIR}
          --config ${PROJECT_BINARY_DIR}/CPackConfig.cmake
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(deploy.package.cpack PROPERTIES
  FIXTURES_SETUP viwid_deb LABELS deploy TIMEOUT 1800)

add_executable(deploy_package_test package_test.cc)
target_link_libraries(deploy_package_test PRIVATE viwid_deploy_test_util GTest::gtest_main
                      viwid_warnings)
target_compile_definitions(deploy_package_test PRIVATE VIWID_VERSION="${PROJECT_VERSION}")
# RUN_SERIAL: the real dpkg -i puts viwid in /usr for a second; nothing else
# should run (and perhaps pick it up) meanwhile. Together they take ~1 s.
gtest_discover_tests(deploy_package_test DISCOVERY_TIMEOUT 30 PROPERTIES LABELS deploy
                     TIMEOUT 300 FIXTURES_REQUIRED viwid_deb RUN_SERIAL TRUE)
