# cathlab_shared: units, framing, protocol codec — compiled by host and firmware alike
# (no heap, no exceptions, no OS).
add_library(cathlab_shared STATIC src/crc32.cpp src/cobs.cpp src/framing.cpp src/codec.cpp)
target_include_directories(cathlab_shared PUBLIC include)
target_link_libraries(cathlab_shared PUBLIC cathlab_proto)
if(COMMAND cathlab_warnings)
  cathlab_warnings(cathlab_shared)
endif()
