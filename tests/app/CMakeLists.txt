# the cathlab program from outside, as a user types it: options, exit codes, messages
if(TARGET cathlab)
  cathlab_test(app_cli_tests cli_test.cpp LIBS LABELS app)
  target_compile_definitions(app_cli_tests PRIVATE CATHLAB_PROGRAM="$<TARGET_FILE:cathlab>")
  add_dependencies(app_cli_tests cathlab)
endif()
