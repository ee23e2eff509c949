# cathlab_session: the trainer's real-time loop without SDL (rig link -> nav engine on a physics
# thread -> fluoroscope frames), the session log and its exact replay, the headless summary.
find_package(nlohmann_json 3 REQUIRED)
add_library(cathlab_session STATIC src/instructor.cpp src/adapt.cpp src/log.cpp src/session.cpp)
target_include_directories(cathlab_session PUBLIC include)
target_link_libraries(cathlab_session PUBLIC cathlab_nav cathlab_render cathlab_rig cathlab_stats
                      PRIVATE cathlab_render_io cathlab_vesselio cathlab_navio nlohmann_json::nlohmann_json)
cathlab_warnings(cathlab_session)
