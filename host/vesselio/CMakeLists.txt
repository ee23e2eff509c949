# cathlab_vesselio: files for the vessel library — scene JSON (nlohmann-json) and VTK XML
# PolyData centrelines (.vtp, expat + zlib). The physics library stays free of file I/O.
find_package(nlohmann_json 3.10 REQUIRED)
find_package(EXPAT REQUIRED)
find_package(ZLIB REQUIRED)
add_library(cathlab_vesselio STATIC src/scene_json.cpp src/vtp.cpp src/import.cpp)
target_include_directories(cathlab_vesselio PUBLIC include PRIVATE src)
target_link_libraries(cathlab_vesselio PUBLIC cathlab_vessel PRIVATE nlohmann_json::nlohmann_json EXPAT::EXPAT ZLIB::ZLIB)
cathlab_warnings(cathlab_vesselio)
