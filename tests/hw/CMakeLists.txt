# hardware checks (label hw): ERC, the exported netlist and the dev-board wiring table against the
# firmware's pin map, the checker's own fault detection, and the committed generated files
# (schematic, wiring table) against their generators.
# The netlist comes from the hw_schematics target (hw-schematics/CMakeLists.txt).
find_program(KICAD_CLI kicad-cli)
find_package(Python3 COMPONENTS Interpreter)
if(NOT KICAD_CLI OR NOT Python3_Interpreter_FOUND)
  message(STATUS "tests/hw: kicad-cli or python3 missing, hw tests not registered")
  return()
endif()

set(HW_SCH ${PROJECT_SOURCE_DIR}/hw-schematics/cathlab-controller.kicad_sch)
set(HW_OUT ${CMAKE_BINARY_DIR}/hw-schematics)
set(HW_ENV ${CMAKE_COMMAND} -E env HOME=${HW_OUT}/home XDG_CONFIG_HOME=${HW_OUT}/home/.config)
set(HW_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/check_netlist.py)

add_test(NAME hw_erc
         COMMAND ${HW_ENV} ${KICAD_CLI} sch erc --severity-all --exit-code-violations
                 -o ${HW_OUT}/erc-test.rpt ${HW_SCH})
add_test(NAME hw_netlist_vs_pinmap
         COMMAND ${Python3_EXECUTABLE} ${HW_CHECK} --netlist ${HW_OUT}/cathlab-controller.xml
                 --pinmap ${CATHLAB_HW_PINMAP} --skip-missing-pinmap)
# the dev-board build's wiring table, by the same checker and wiring rules as the netlist
set(HW_WIRING --wiring ${PROJECT_SOURCE_DIR}/hw-schematics/docs/devboard-wiring.md
              --devboard ${PROJECT_SOURCE_DIR}/hw-schematics/devboard.json)
add_test(NAME hw_devboard_wiring_vs_pinmap
         COMMAND ${Python3_EXECUTABLE} ${HW_CHECK} ${HW_WIRING} --pinmap ${CATHLAB_HW_PINMAP} --skip-missing-pinmap)
add_test(NAME hw_checker_catches_faults
         COMMAND ${Python3_EXECUTABLE} ${HW_CHECK} --netlist ${HW_OUT}/cathlab-controller.xml ${HW_WIRING}
                 --pinmap ${CATHLAB_HW_PINMAP} --self-test --skip-missing-pinmap)
add_test(NAME hw_schematic_generated
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_generated.py
                 ${PROJECT_SOURCE_DIR}/hw-schematics ${HW_OUT}/regen)
set_tests_properties(hw_erc hw_netlist_vs_pinmap hw_devboard_wiring_vs_pinmap hw_checker_catches_faults
                     hw_schematic_generated PROPERTIES LABELS hw TIMEOUT 60)
# until the firmware's board folder is in the tree the pin map checks report "skipped"
set_tests_properties(hw_netlist_vs_pinmap hw_devboard_wiring_vs_pinmap hw_checker_catches_faults
                     PROPERTIES SKIP_RETURN_CODE 77)
if(NOT EXISTS ${CATHLAB_HW_PINMAP})
  message(WARNING "tests/hw: no firmware pin map at ${CATHLAB_HW_PINMAP}; the netlist check will be skipped")
endif()
add_test(NAME hw_docs_consistent
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py
                 ${PROJECT_SOURCE_DIR}/hw-schematics ${CATHLAB_HW_PINMAP})
set_tests_properties(hw_docs_consistent PROPERTIES LABELS hw TIMEOUT 60 SKIP_RETURN_CODE 77)
