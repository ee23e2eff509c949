# cathlab_render_io — files for the render library: PNG frames and the headless run (frames +
# JSON summary). Kept apart so that cathlab_render itself does no file I/O.
find_package(PNG REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(cathlab_render_io src/png.cpp src/headless.cpp src/demo_script.cpp)
target_include_directories(cathlab_render_io PUBLIC include)
target_link_libraries(cathlab_render_io PUBLIC cathlab_render PRIVATE PNG::PNG nlohmann_json::nlohmann_json)
cathlab_warnings(cathlab_render_io)
