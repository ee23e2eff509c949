# navigation engine: insertion, placement, relaxation, the paper's scenarios
cathlab_test(nav_tests engine_test.cpp scenario_test.cpp arch_cobra_test.cpp LIBS cathlab_navio LABELS nav)
target_include_directories(nav_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# the sim command end to end on the paper's Fig. 7 manoeuvre (exit code 1 if a step failed)
if(TARGET cathlab)
  add_test(NAME nav_sim_cli COMMAND cathlab sim builtin:y_tube --catheter pigtail_ytube
           --script ${PROJECT_SOURCE_DIR}/docs/examples/moves/ytube_paper.txt --head-element-mm 1
           --shaft-element-mm 2 --head-region-mm 60 --json)
  set_tests_properties(nav_sim_cli PROPERTIES LABELS nav PASS_REGULAR_EXPRESSION "\"failed_steps\": 0")
  # the designer's table: two catheters on two scenes, every pair runs, and a row per pair
  add_test(NAME nav_compare_cli COMMAND cathlab compare --catheters pigtail_ytube,straight
           --scenes builtin:y_tube,builtin:straight_tube --script ${PROJECT_SOURCE_DIR}/docs/examples/moves/ytube_paper.txt
           --json)
  set_tests_properties(nav_compare_cli PROPERTIES LABELS nav
                       PASS_REGULAR_EXPRESSION "\"catheter\": \"straight\", \"scene\": \"builtin:straight_tube\", \"error\": null.*\"failed_pairs\": 0")
  # an unknown catheter is an error naming it, exit 2
  add_test(NAME nav_compare_cli_bad COMMAND cathlab compare --catheters no_such --scenes builtin:y_tube
           --script ${PROJECT_SOURCE_DIR}/docs/examples/moves/ytube_paper.txt)
  set_tests_properties(nav_compare_cli_bad PROPERTIES LABELS nav PASS_REGULAR_EXPRESSION "no_such")
endif()
# the speed paths (rigid move of a free catheter, per-call budget, predictor placement, the
# wall's material-slot shortcuts: wall_test reaches host/nav/src through the private path)
cathlab_test(nav_speed_tests speed_test.cpp wall_test.cpp LIBS cathlab_navio LABELS nav)
target_include_directories(nav_speed_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host/nav/src)
# the lagged Coulomb wall friction (reaches host/nav/src's wall.hpp through the private path)
cathlab_test(nav_friction_tests friction_test.cpp LIBS cathlab_navio LABELS nav)
target_include_directories(nav_friction_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host/nav/src)
# the allocation-counting operator new / delete of engine_test.cpp pair malloc and free by design;
# GCC (at -O1, the sanitizer build) reports them as mismatched once they are inlined
set_source_files_properties(engine_test.cpp PROPERTIES COMPILE_OPTIONS "-Wno-mismatched-new-delete")
