find_package(ZLIB REQUIRED)
cathlab_test(vesselio_tests vtp_test.cpp scene_json_test.cpp
             LIBS cathlab_vesselio ZLIB::ZLIB LABELS vessel)
cathlab_warnings(vesselio_tests)
