# cathlab_present — thin front end: shows an RGBA picture in a window, returns input events.
# SDL2 lives in the window module alone (libcathlab_window.so in the build's lib/), which the
# presenter opens with dlopen when a window is made: the subcommands without a window do not load
# SDL, PulseAudio and X11 at start-up.
find_package(SDL2 REQUIRED)
add_library(cathlab_window MODULE src/sdl_window.cpp)
target_include_directories(cathlab_window PRIVATE include ${PROJECT_SOURCE_DIR}/host/render/include)
target_link_libraries(cathlab_window PRIVATE SDL2::SDL2)
set_target_properties(cathlab_window PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
                      CXX_VISIBILITY_PRESET hidden PREFIX "lib" OUTPUT_NAME cathlab_window)
cathlab_warnings(cathlab_window)

add_library(cathlab_present src/presenter.cpp)
target_include_directories(cathlab_present PUBLIC include)
target_link_libraries(cathlab_present PUBLIC cathlab_render PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(cathlab_present cathlab_window)
cathlab_warnings(cathlab_present)
