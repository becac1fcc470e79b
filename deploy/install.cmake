# Installation of what deploy/ ships (included from the top-level
# CMakeLists.txt): the systemd unit, the default configuration and the docs.
# The binaries install from daemon/ and clients/tool/ (component "runtime",
# the default component the top level sets), the client library, headers and
# CMake package config from clients/lib/ ("dev"), the Python client from
# clients/python/ ("python").
#
# The unit and the configuration depend on the prefix used AT INSTALL TIME
# (cpack installs with prefix /usr whatever the build was configured with), so
# deploy/cmake/install_runtime.cmake.in computes their places then:
#   units:  <prefix>/${VIWID_SYSTEMD_UNIT_DIR}/viwidd.service and
#           viwid-nexmon.service (the nexmon_csi bridge), with ExecStart= and
#           the --config path rewritten to the installed ones;
#   config: <sysconfdir>/viwid/viwidd.textproto, where <sysconfdir> follows
#           GNUInstallDirs: /etc for the prefixes / and /usr, /etc/opt/... for
#           /opt/..., <prefix>/etc otherwise; an absolute
#           CMAKE_INSTALL_SYSCONFDIR is used as given. An existing file is
#           never overwritten (local edits survive `cmake --install`); the
#           pristine default is always at <datadir>/viwid/viwidd.textproto.

# systemd reads units from /usr/lib/systemd/system and /usr/local/lib/systemd/system.
set(VIWID_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING
    "Where the systemd unit is installed, relative to the install prefix")

set(VIWID_DEPLOY_SOURCE_DIR ${CMAKE_CURRENT_LIST_DIR})
set(VIWID_DEPLOY_BINARY_DIR ${CMAKE_BINARY_DIR}/deploy)
configure_file(${CMAKE_CURRENT_LIST_DIR}/cmake/install_runtime.cmake.in
  ${VIWID_DEPLOY_BINARY_DIR}/install_runtime.cmake @ONLY)
install(SCRIPT ${VIWID_DEPLOY_BINARY_DIR}/install_runtime.cmake COMPONENT runtime)

install(FILES ${CMAKE_CURRENT_LIST_DIR}/viwidd.textproto
  DESTINATION ${CMAKE_INSTALL_DATADIR}/viwid COMPONENT runtime)

# Docs: the README and every page of docs/.
file(GLOB VIWID_DOC_PAGES ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${VIWID_DOC_PAGES}
  DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
