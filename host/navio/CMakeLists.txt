# cathlab_navio: files for navigation — catheter definitions (JSON, nlohmann-json) and move
# scripts. The engine (cathlab_nav) stays free of file I/O.
find_package(nlohmann_json 3.10 REQUIRED)
add_library(cathlab_navio STATIC src/catheter_json.cpp src/script.cpp)
target_include_directories(cathlab_navio PUBLIC include PRIVATE src)
target_link_libraries(cathlab_navio PUBLIC cathlab_nav PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(cathlab_navio PRIVATE CATHLAB_CATHETER_DIR="${PROJECT_SOURCE_DIR}/data/catheters")
cathlab_warnings(cathlab_navio)
