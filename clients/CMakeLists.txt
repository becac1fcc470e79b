# clients/: the channel simulator, the scenario simulator, the C++ client
# library, the `viwid` command-line tool and the Python client.
foreach(part channel_sim sim lib tool python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
