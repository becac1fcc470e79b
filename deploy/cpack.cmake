# The Debian package (included from the top-level CMakeLists.txt):
#   cpack -G DEB          (in a build directory, after building)
# makes viwid_<version>_<arch>.deb with everything `cmake --install` installs,
# under /usr, and the configuration under /etc (deploy/install.cmake decides
# that at install time, so it holds whatever prefix the build was configured
# with). The unit ships disabled: the maintainer scripts (deploy/debian/) only
# tell systemd about it and never enable or start it.
set(CPACK_GENERATOR DEB)
set(CPACK_SOURCE_GENERATOR "")
set(CPACK_PACKAGE_NAME viwid)
set(CPACK_PACKAGE_VENDOR "viwid")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION
    "viwidd fuses WiFi bearings (from CSI) with drifting odometry in a fixed-lag "
    "smoother and publishes drift-corrected poses and an AP map over ZeroMQ. "
    "The package holds the daemon and its systemd unit (disabled), the viwid tool, "
    "the C++ client library with headers and CMake package config, and the Python client.")
set(CPACK_PACKAGE_CONTACT "viwid maintainers <viwid@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # viwid_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Shared-library dependencies are computed by dpkg-shlibdeps (dpkg-dev);
# adduser is for the postinst's system user.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser")
# The Python client needs these; the daemon and the tool do not.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3, python3-zmq, python3-protobuf")
# Building against the client library needs the headers of what it links;
# `viwid import --rosbag` needs python3-rosbag.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "libprotobuf-dev, libzmq3-dev, cppzmq-dev, python3-rosbag")

# The configuration is a conffile: dpkg keeps local edits over upgrades and
# removes it only on purge.
set(VIWID_DEB_CONTROL_DIR ${CMAKE_BINARY_DIR}/deploy/debian)
file(WRITE ${VIWID_DEB_CONTROL_DIR}/conffiles "/etc/viwid/viwidd.textproto\n")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_LIST_DIR}/debian/postinst
    ${CMAKE_CURRENT_LIST_DIR}/debian/prerm
    ${CMAKE_CURRENT_LIST_DIR}/debian/postrm
    ${VIWID_DEB_CONTROL_DIR}/conffiles)
# Scripts 0755, conffiles 0644, whatever the checkout's modes are.
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)

include(CPack)
