# cathlab_vessel: vessel tube geometry (centrelines, radii, tree topology), the nearest-point
# query and the wall potential of paper Section 3. Eigen only; no file I/O (see host/vesselio).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
add_library(cathlab_vessel STATIC
  src/centreline.cpp
  src/tree.cpp
  src/index.cpp
  src/query.cpp
  src/scene.cpp
  src/builtin.cpp)
target_include_directories(cathlab_vessel PUBLIC include PRIVATE src)
target_link_libraries(cathlab_vessel PUBLIC Eigen3::Eigen)
cathlab_warnings(cathlab_vessel)
