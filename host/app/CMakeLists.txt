# the cathlab program: one executable, one subcommand per tool (see src/commands.cpp)
add_executable(cathlab src/main.cpp src/commands.cpp src/demo_cmd.cpp src/scene_cmd.cpp src/rod_cmd.cpp src/sim_cmd.cpp
                       src/bench_nav_cmd.cpp)
target_include_directories(cathlab PRIVATE src)
target_link_libraries(cathlab PRIVATE cathlab_shared cathlab_vesselio cathlab_rodio cathlab_navio nlohmann_json::nlohmann_json)
set_source_files_properties(src/bench_nav_cmd.cpp PROPERTIES COMPILE_DEFINITIONS CATHLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cathlab_warnings(cathlab)
