cathlab_test(shared_tests
  units_test.cpp crc32_test.cpp cobs_test.cpp framing_test.cpp codec_test.cpp sequence_test.cpp
  protoc_interop_test.cpp
  LIBS cathlab_shared LABELS shared)
# the protoc interop test needs protoc and the .proto at run time
target_compile_definitions(shared_tests PRIVATE CATHLAB_PROTO_DIR="${PROJECT_SOURCE_DIR}/proto")
