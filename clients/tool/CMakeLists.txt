# The `viwid` command-line tool. Its logic lives in viwid_tool_core (a static
# library the tests link); main.cc only dispatches to the subcommands.
set(VIWID_TOOL_CORE_SRCS
  src/ap_map_io.cc
  src/args.cc
  src/bearings_csv.cc
  src/eval.cc
  src/eval_report.cc
  src/json.cc
  src/npy.cc
  src/npz.cc
  src/text.cc
  src/tum.cc)
add_library(viwid_tool_core STATIC ${VIWID_TOOL_CORE_SRCS})
target_include_directories(viwid_tool_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(viwid_tool_core
  PUBLIC viwid_io viwid_proto Eigen3::Eigen
  PRIVATE PkgConfig::LIBZIP viwid_warnings)
