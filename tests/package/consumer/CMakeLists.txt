# A user project: find_package(keepout) and link keepout::keepout.
cmake_minimum_required(VERSION 3.25)
project(keepout_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(keepout REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE keepout::keepout)
