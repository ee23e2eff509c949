cathlab_test(vessel_tests centreline_test.cpp tree_test.cpp query_test.cpp index_test.cpp scene_test.cpp
             LIBS cathlab_vessel LABELS vessel)
target_include_directories(vessel_tests PRIVATE ${PROJECT_SOURCE_DIR}/host/vessel/src ${CMAKE_CURRENT_SOURCE_DIR})
cathlab_warnings(vessel_tests)
