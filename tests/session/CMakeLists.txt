cathlab_test(session_tests latest_test.cpp log_test.cpp adapt_test.cpp instructor_test.cpp session_test.cpp
  slow_physics_test.cpp frontend_keys_test.cpp
  LIBS cathlab_session cathlab_render_io LABELS app ONE_PROCESS SessionE2E)
