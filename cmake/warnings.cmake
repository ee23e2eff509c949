# project-wide warnings; applied per target with cathlab_warnings(target) (cathlab_test does it
# for every test). With GCC, the compiler the project is built and tested with, a warning is an
# error (CATHLAB_WERROR, on by default): the tree is kept warning-free, so a new warning is seen
# where it is made. Other compilers (clang for the fuzz build) warn without failing.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(_werror_default ON)
else()
  set(_werror_default OFF)
endif()
option(CATHLAB_WERROR "treat warnings as errors" ${_werror_default})
function(cathlab_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
  if(CATHLAB_WERROR)
    # maybe-uninitialized stays a warning: GCC 12 reports it inside Eigen's inlined assignments
    # at -O1 with assertions (the sanitizer build), where every value is written before use
    target_compile_options(${target} PRIVATE -Werror -Wno-error=maybe-uninitialized)
  endif()
endfunction()
