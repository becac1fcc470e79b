# The `viwid` command-line tool. Its logic, including every subcommand, lives
# in viwid_tool_core (a static library the tests link); main.cc only calls
# RunCommand.

# Python scripts compiled in as strings (no data file to install or find):
# `viwid_embed_script(<out.cc> <script.py> <C++ constant>)`.
function(viwid_embed_script out script name)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${script} -DOUT=${out} -DNAME=${name}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/plots/embed.cmake
    DEPENDS ${script} ${CMAKE_CURRENT_SOURCE_DIR}/plots/embed.cmake
    COMMENT "Embedding ${script}"
    VERBATIM)
endfunction()

# The plot script of `viwid eval --plots`.
set(VIWID_PLOT_CC ${CMAKE_CURRENT_BINARY_DIR}/plot_script.cc)
viwid_embed_script(${VIWID_PLOT_CC} ${CMAKE_CURRENT_SOURCE_DIR}/plots/viwid_plots.py kPlotScript)
# The rosbag reader of `viwid import --rosbag`: the Python client's module
# viwid.rosbag_import (self-contained: it imports nothing else of the
# package), so the tool runs it with Debian's python3 whether or not the
# package is installed or on PYTHONPATH.
set(VIWID_ROSBAG_CC ${CMAKE_CURRENT_BINARY_DIR}/rosbag_script.cc)
viwid_embed_script(${VIWID_ROSBAG_CC} ${PROJECT_SOURCE_DIR}/clients/python/viwid/rosbag_import.py
                   kRosbagScript)

# The readers and writers of users' files (TUM, bearings CSV, AP CSV/JSON,
# .npy/.npz, nexmon_csi frames and pcaps): no sockets, no estimator, so the
# fuzz targets of test/fuzz build them alone.
add_library(viwid_tool_formats STATIC
  src/ap_map_io.cc
  src/bearings_csv.cc
  src/json.cc
  src/nexmon_assembler.cc
  src/nexmon_frame.cc
  src/nexmon_pcap.cc
  src/npy.cc
  src/npz.cc
  src/npz_csi.cc
  src/text.cc
  src/tum.cc
  src/udp_payload.cc)
target_include_directories(viwid_tool_formats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(viwid_tool_formats PUBLIC viwid_io viwid_proto Eigen3::Eigen
                      PRIVATE PkgConfig::LIBZIP PkgConfig::PCAP viwid_warnings)

# glog set up for executables that print user output: library messages
# counted, not printed (include/viwid/tool/logging.h). The bench tools link it
# too.
add_library(viwid_tool_logging STATIC src/logging.cc)
target_include_directories(viwid_tool_logging PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(viwid_tool_logging PUBLIC glog::glog PRIVATE viwid_warnings)

add_library(viwid_tool_core STATIC
  src/args.cc
  src/cmd_calibrate.cc
  src/cmd_eval.cc
  src/cmd_import.cc
  src/cmd_keygen.cc
  src/cmd_map.cc
  src/cmd_nexmon.cc
  src/cmd_record.cc
  src/cmd_replay.cc
  src/cmd_run.cc
  src/cmd_simulate.cc
  src/cmd_status.cc
  src/cmd_view.cc
  src/commands.cc
  src/convert.cc
  src/daemon_options.cc
  src/eval.cc
  src/eval_report.cc
  src/flow_control.cc
  src/importer.cc
  src/nexmon_flags.cc
  src/offline_run.cc
  src/plots.cc
  src/progress.cc
  src/rosbag_import.cc
  src/simulate.cc
  src/stop_signal.cc
  src/turn_report.cc
  src/udp_listener.cc
  src/view_http.cc
  src/view_page.cc
  src/view_state.cc
  ${VIWID_PLOT_CC}
  ${VIWID_ROSBAG_CC})
target_include_directories(viwid_tool_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(viwid_tool_core
  PUBLIC viwid_tool_formats viwid_tool_logging viwid_client viwid_daemon viwid_io viwid_proto viwid_sim viwid_sim_csi viwid_csi Eigen3::Eigen
  PRIVATE PkgConfig::LIBZIP viwid_warnings)

# `viwid view`'s page: plain files, installed beside the binary's data
# (<prefix>/share/viwid/view), found there at run time, or in this source tree
# for a binary run from the build tree (view_page.cc).
target_compile_definitions(viwid_tool_core PRIVATE
  VIWID_VIEW_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/view")
install(FILES view/index.html view/view.js view/view.css
  DESTINATION ${CMAKE_INSTALL_DATADIR}/viwid/view COMPONENT runtime)

add_executable(viwid src/main.cc)
target_link_libraries(viwid PRIVATE viwid_tool_core viwid_warnings)
install(TARGETS viwid RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
