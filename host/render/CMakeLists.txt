# cathlab_render — forms a fluoroscope image from the anatomy, the catheter and the C-arm.
# no graphics library, no file I/O: pixels in memory only (PNG and SDL live beside it).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
add_library(cathlab_render
  src/anatomy.cpp
  src/carm.cpp
  src/tubes.cpp
  src/body.cpp
  src/contrast.cpp
  src/font.cpp
  src/hud.cpp
  src/fluoroscope.cpp
  src/scenes.cpp)
target_include_directories(cathlab_render PUBLIC include PRIVATE src)
target_link_libraries(cathlab_render PUBLIC Eigen3::Eigen)
cathlab_warnings(cathlab_render)
# lets the pixel loops vectorise (sqrt without errno, selects over possibly-inf divisions);
# IEEE results, infinities and NaN handling are unchanged (this is not -ffast-math)
target_compile_options(cathlab_render PRIVATE -fno-math-errno -fno-trapping-math)
