# One set of warnings for every target of the project: the layers, the CLI,
# the tests, the benchmarks, the Python module and the fuzz harnesses
# (docs/testing.md, "Warnings"). They are errors, under g++ 12 and clang 14
# alike, so a new warning fails the build where it is written.
#   -Wall -Wextra -Wpedantic  the standard sets, and ISO C++ only
#   -Wshadow                  a name that hides another is a bug in waiting
# KEEPOUT_WERROR=OFF keeps them warnings, for a compiler newer than these two.
option(KEEPOUT_WERROR "Treat the project's warnings as errors" ON)

set(KEEPOUT_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow)
if(KEEPOUT_WERROR)
  list(APPEND KEEPOUT_WARNING_FLAGS -Werror)
endif()

function(keepout_warnings target)
  target_compile_options(${target} PRIVATE ${KEEPOUT_WARNING_FLAGS})
endfunction()
