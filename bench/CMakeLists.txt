find_package(benchmark REQUIRED)
file(GLOB KEEPOUT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(keepout_bench ${KEEPOUT_BENCH_SOURCES})
keepout_warnings(keepout_bench)
target_link_libraries(keepout_bench PRIVATE keepout benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(keepout_bench PRIVATE KEEPOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The worst case in instructions (docs/performance.md): the driver that
# scripts/worst_case_instructions.py runs natively and under callgrind. It
# shares the worst-case search with tests/test_safety_worst_case.cpp, and
# needs valgrind's client requests (Debian's valgrind package).
include(CheckIncludeFileCXX)
check_include_file_cxx(valgrind/callgrind.h KEEPOUT_HAVE_CALLGRIND_H)
if(KEEPOUT_HAVE_CALLGRIND_H)
  add_executable(keepout_worst_case_driver worst_case_driver.cpp)
  keepout_warnings(keepout_worst_case_driver)
  target_include_directories(keepout_worst_case_driver PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(keepout_worst_case_driver PRIVATE keepout)
  target_compile_definitions(keepout_worst_case_driver PRIVATE KEEPOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
