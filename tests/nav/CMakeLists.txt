# navigation engine: insertion, placement, relaxation, the paper's scenarios
cathlab_test(nav_tests engine_test.cpp scenario_test.cpp LIBS cathlab_nav LABELS nav)
target_include_directories(nav_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
