# A user project: find_package(keepout), a C++ program on keepout::keepout and
# a C99 program on the C interface (keepout.h), which needs keepout::control.
cmake_minimum_required(VERSION 3.25)
project(keepout_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(keepout REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE keepout::keepout)
add_executable(consumer_c main_c.c)
set_target_properties(consumer_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(consumer_c PRIVATE -Wall -Wextra -Werror -pedantic)
target_link_libraries(consumer_c PRIVATE keepout::control m)
