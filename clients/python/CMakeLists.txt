# The Python client (package `viwid`), on Debian's python3-zmq and
# python3-protobuf. It is assembled in <build>/python beside the generated
# viwid/v1/*_pb2.py (proto/CMakeLists.txt), so PYTHONPATH=<build>/python
# imports both the package and its message classes:
#   PYTHONPATH=build/python /usr/bin/python3 -c "import viwid"
set(VIWID_PY_PACKAGE_SRCS
  viwid/__init__.py
  viwid/client.py
  viwid/endpoints.py
  viwid/keys.py
  viwid/poses.py
  viwid/recording.py
  viwid/rosbag_import.py)
set(VIWID_PY_PACKAGE_OUT)
foreach(f ${VIWID_PY_PACKAGE_SRCS})
  set(out ${CMAKE_BINARY_DIR}/python/${f})
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${out}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f}
    VERBATIM)
  list(APPEND VIWID_PY_PACKAGE_OUT ${out})
endforeach()
add_custom_target(viwid_python ALL DEPENDS ${VIWID_PY_PACKAGE_OUT})
add_dependencies(viwid_python viwid_proto_python)

# Installed where Debian's python3 looks: <prefix>/lib/python3/dist-packages.
set(VIWID_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where the Python package is installed, relative to the prefix")
install(DIRECTORY ${CMAKE_BINARY_DIR}/python/viwid DESTINATION ${VIWID_PYTHON_INSTALL_DIR}
  COMPONENT python
  FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(PROGRAMS examples/print_poses.py DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples
  COMPONENT python)
