# rod mechanics: FD consistency, solver, accuracy against tests/data/accuracy
cathlab_test(rod_tests rotation_test.cpp element_test.cpp block_tridiag_test.cpp solver_test.cpp
             accuracy_test.cpp reference_tables_test.cpp compliance_test.cpp invariants_test.cpp element_soa_test.cpp LIBS cathlab_rod LABELS rod)
target_include_directories(rod_tests PRIVATE ${PROJECT_SOURCE_DIR}/host/rod/src ${CMAKE_CURRENT_SOURCE_DIR})
cathlab_test(rod_io_tests problem_io_test.cpp LIBS cathlab_rodio LABELS rod)
# the allocation-counting operator new / delete of invariants_test.cpp pair malloc and free by
# design; GCC (at -O1, the sanitizer build) reports them as mismatched once they are inlined
set_source_files_properties(invariants_test.cpp PROPERTIES COMPILE_OPTIONS "-Wno-mismatched-new-delete")
