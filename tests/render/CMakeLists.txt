cathlab_test(render_tests carm_test.cpp tubes_test.cpp contrast_test.cpp fluoroscope_test.cpp font_test.cpp
             LIBS cathlab_render LABELS render)
cathlab_test(render_io_tests png_test.cpp headless_test.cpp LIBS cathlab_render_io LABELS render)
