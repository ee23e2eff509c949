# cathlab_nav: the catheter inside the vessels (paper Sec. 5): insertion through the sheath,
# tangential placement, Newton relaxation on elastic + wall energy. Depends on rod and vessel
# only; no file I/O (catheter files and move scripts: cathlab_navio below).
add_library(cathlab_nav STATIC
  src/catheter.cpp src/model.cpp src/wall.cpp src/feed.cpp src/place.cpp src/relax.cpp src/measure.cpp
  src/engine.cpp)
target_include_directories(cathlab_nav PUBLIC include PRIVATE src)
target_link_libraries(cathlab_nav PUBLIC cathlab_rod cathlab_vessel)
cathlab_warnings(cathlab_nav)
