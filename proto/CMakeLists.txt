# generated nanopb C for the wire contract; the runtime comes from Debian's libnanopb-dev on
# the host and from the same-version Debian source package on the MCU (firmware/CMakeLists.txt).
include(${PROJECT_SOURCE_DIR}/cmake/nanopb.cmake)
cathlab_nanopb_generate(RIG_PB_SRCS ${CMAKE_CURRENT_BINARY_DIR}/gen ${CMAKE_CURRENT_SOURCE_DIR}/rig.proto)

if(NOT TARGET nanopb::protobuf-nanopb-static)
  find_package(nanopb CONFIG REQUIRED)
endif()
add_library(cathlab_proto STATIC ${RIG_PB_SRCS})
target_include_directories(cathlab_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(cathlab_proto PUBLIC nanopb::protobuf-nanopb-static)
