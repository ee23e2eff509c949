cathlab_test(render_tests carm_test.cpp tubes_test.cpp contrast_test.cpp fluoroscope_test.cpp font_test.cpp
             LIBS cathlab_render LABELS render)
cathlab_test(render_io_tests png_test.cpp headless_test.cpp LIBS cathlab_render_io LABELS render)
# the subcommand end to end: a short scripted session written as PNGs + JSON
add_test(NAME render_demo_cli
         COMMAND cathlab render-demo --out ${CMAKE_BINARY_DIR}/render-demo-test --frames 6 --size 64)
set_tests_properties(render_demo_cli PROPERTIES LABELS render)
