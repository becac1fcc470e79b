# A project outside viwid that uses the installed client library, the way a
# user's robot code would. Configured against a temporary install prefix by
# test/clients/install_consumer.cmake.
cmake_minimum_required(VERSION 3.16)
project(viwid_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(viwid 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE viwid::client)
