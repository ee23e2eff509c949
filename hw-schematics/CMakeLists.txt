# hw-schematics: ERC, netlist, PDF and BOM of the controller board, made by the build with
# kicad-cli (KiCad 9, from bookworm-backports: tools/setup). Nothing exported is committed.
# Outputs go to ${CMAKE_BINARY_DIR}/hw-schematics/. Without kicad-cli the target is skipped.

find_program(KICAD_CLI kicad-cli)
find_package(Python3 COMPONENTS Interpreter)

set(HW_SCH ${CMAKE_CURRENT_SOURCE_DIR}/cathlab-controller.kicad_sch)
set(HW_OUT ${CMAKE_BINARY_DIR}/hw-schematics)
# the firmware's one pin map of the real target; the netlist is checked against it
set(CATHLAB_HW_PINMAP ${PROJECT_SOURCE_DIR}/firmware/boards/cathlab_f411/pinmap.json
    CACHE FILEPATH "firmware pin map the schematic is checked against")
set(HW_INPUTS ${HW_SCH} ${CMAKE_CURRENT_SOURCE_DIR}/cathlab.kicad_sym
    ${CMAKE_CURRENT_SOURCE_DIR}/cathlab-controller.kicad_pro ${CMAKE_CURRENT_SOURCE_DIR}/sym-lib-table)

if(NOT KICAD_CLI)
  message(STATUS "hw-schematics: kicad-cli not found (tools/setup installs KiCad 9 from bookworm-backports); "
                 "schematic exports and hw tests are skipped")
  return()
endif()

execute_process(COMMAND ${KICAD_CLI} version OUTPUT_VARIABLE KICAD_CLI_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE)
message(STATUS "hw-schematics: kicad-cli ${KICAD_CLI_VERSION}")

# kicad-cli writes its settings under $HOME; keep them inside the build tree so that a build
# never depends on (or edits) the user's KiCad configuration
set(HW_ENV ${CMAKE_COMMAND} -E env HOME=${HW_OUT}/home XDG_CONFIG_HOME=${HW_OUT}/home/.config)
set(BOM_FIELDS "Reference,Value,Footprint,Manufacturer,MPN,Alternative,\${QUANTITY}")
set(BOM_LABELS "Refs,Value,Footprint,Manufacturer,MPN,Alternative,Qty")

# erc first: a violation (error or warning) fails the build
add_custom_command(
  OUTPUT ${HW_OUT}/erc.rpt
  COMMAND ${CMAKE_COMMAND} -E make_directory ${HW_OUT}/home
  # report to a temporary name first: a failing erc must not leave an up-to-date erc.rpt behind
  COMMAND ${HW_ENV} ${KICAD_CLI} sch erc --severity-all --exit-code-violations -o ${HW_OUT}/erc.rpt.tmp ${HW_SCH}
  COMMAND ${CMAKE_COMMAND} -E rename ${HW_OUT}/erc.rpt.tmp ${HW_OUT}/erc.rpt
  DEPENDS ${HW_INPUTS}
  COMMENT "kicad-cli: ERC of cathlab-controller"
  VERBATIM)
add_custom_command(
  OUTPUT ${HW_OUT}/cathlab-controller.xml ${HW_OUT}/cathlab-controller.net
         ${HW_OUT}/cathlab-controller.pdf ${HW_OUT}/cathlab-controller-bom.csv
  COMMAND ${HW_ENV} ${KICAD_CLI} sch export netlist --format kicadxml -o ${HW_OUT}/cathlab-controller.xml ${HW_SCH}
  COMMAND ${HW_ENV} ${KICAD_CLI} sch export netlist --format kicadsexpr -o ${HW_OUT}/cathlab-controller.net ${HW_SCH}
  COMMAND ${HW_ENV} ${KICAD_CLI} sch export pdf -o ${HW_OUT}/cathlab-controller.pdf ${HW_SCH}
  COMMAND ${HW_ENV} ${KICAD_CLI} sch export bom --fields ${BOM_FIELDS} --labels ${BOM_LABELS}
          --group-by Value,Footprint,MPN,Alternative -o ${HW_OUT}/cathlab-controller-bom.csv ${HW_SCH}
  DEPENDS ${HW_INPUTS} ${HW_OUT}/erc.rpt
  COMMENT "kicad-cli: netlist, PDF and BOM of cathlab-controller"
  VERBATIM)
add_custom_target(hw_schematics ALL
  DEPENDS ${HW_OUT}/erc.rpt ${HW_OUT}/cathlab-controller.xml ${HW_OUT}/cathlab-controller.pdf
          ${HW_OUT}/cathlab-controller-bom.csv)
# tests (label hw) are registered in tests/hw/CMakeLists.txt
