# the cathlab program: one executable, one subcommand per tool (see src/commands.cpp).
# One source / one library per line: this file merges with git's union driver (.gitattributes).
add_executable(cathlab src/main.cpp src/commands.cpp)
target_include_directories(cathlab PRIVATE src)
cathlab_warnings(cathlab)
target_sources(cathlab PRIVATE src/demo_cmd.cpp)
target_link_libraries(cathlab PRIVATE cathlab_shared)
target_sources(cathlab PRIVATE src/render_demo_cmd.cpp)
target_link_libraries(cathlab PRIVATE cathlab_render_io)
target_link_libraries(cathlab PRIVATE cathlab_present)
target_sources(cathlab PRIVATE src/rig_cmd.cpp)
target_link_libraries(cathlab PRIVATE cathlab_rig)
target_sources(cathlab PRIVATE src/scene_cmd.cpp)
target_link_libraries(cathlab PRIVATE cathlab_vesselio)
