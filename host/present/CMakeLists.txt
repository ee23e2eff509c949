# cathlab_present — thin SDL2 front end: shows an RGBA picture in a window, returns input events.
find_package(SDL2 REQUIRED)
add_library(cathlab_present src/presenter.cpp)
target_include_directories(cathlab_present PUBLIC include)
target_link_libraries(cathlab_present PUBLIC cathlab_render PRIVATE SDL2::SDL2)
cathlab_warnings(cathlab_present)
