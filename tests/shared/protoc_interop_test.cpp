// proves the frames carry standard protobuf: payloads made by the official protoc tool decode
// with our codec, and our payloads decode with protoc.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "cathlab/wire/codec.hpp"

namespace cathlab::wire {
namespace {

std::string tmp_path(const char* name) { return ::testing::TempDir() + name; }

// runs a shell command, returns its stdout as bytes; ok=false if it failed
std::string run(const std::string& cmd, bool& ok) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  ok = p != nullptr;
  if (!p) return out;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ok = pclose(p) == 0;
  return out;
}

TEST(ProtocInterop, ProtocEncodedDeviceMessageDecodes) {
  const std::string txt = tmp_path("frame.txtpb");
  std::ofstream(txt) << "frame { seq: 4242 t_us: 9000000000 insertion_counts: -17 twist_counts: 123456 "
                        "inputs: 5 status: 2 sample_period_us: 1000 }\n";
  bool ok = false;
  const std::string bin = run("protoc --encode=cathlab.rig.DeviceMessage -I " CATHLAB_PROTO_DIR " rig.proto < " + txt, ok);
  ASSERT_TRUE(ok) << "protoc --encode failed";
  ASSERT_FALSE(bin.empty());

  DeviceMessage m{};
  ASSERT_EQ(decode_payload(reinterpret_cast<const std::uint8_t*>(bin.data()), bin.size(), m), DecodeError::kNone);
  ASSERT_EQ(m.which_body, cathlab_rig_DeviceMessage_frame_tag);
  EXPECT_EQ(m.body.frame.seq, 4242u);
  EXPECT_EQ(m.body.frame.t_us, 9000000000ull);
  EXPECT_EQ(m.body.frame.insertion_counts, -17);
  EXPECT_EQ(m.body.frame.twist_counts, 123456);
  EXPECT_EQ(m.body.frame.inputs, 5u);
  EXPECT_EQ(m.body.frame.status, 2u);

  // and the framed version of protoc's bytes goes through the full stream decoder
  std::vector<std::uint8_t> f(frame_max_encoded(bin.size()) + 1);
  f[0] = kDelimiter;
  const std::size_t n = frame_encode(reinterpret_cast<const std::uint8_t*>(bin.data()), bin.size(), f.data() + 1, f.size() - 1);
  ASSERT_GT(n, 0u);
  DeviceMessageDecoder d;
  int got = 0;
  d.feed(f.data(), n + 1, [&](const DeviceMessage& x) { got += x.body.frame.seq == 4242u; });
  EXPECT_EQ(got, 1);
}

TEST(ProtocInterop, OurHostCommandDecodesWithProtoc) {
  HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = cathlab_rig_HostCommand_bench_motion_tag;
  c.body.bench_motion.insertion_delta_counts = -500;
  c.body.bench_motion.twist_delta_counts = 64;
  c.body.bench_motion.samples = 10;
  std::uint8_t buf[kMaxHostPayload];
  const std::size_t n = encode_payload(c, buf, sizeof buf);
  ASSERT_GT(n, 0u);
  const std::string bin = tmp_path("cmd.bin");
  std::ofstream(bin, std::ios::binary).write(reinterpret_cast<const char*>(buf), static_cast<std::streamsize>(n));
  bool ok = false;
  const std::string txt = run("protoc --decode=cathlab.rig.HostCommand -I " CATHLAB_PROTO_DIR " rig.proto < " + bin, ok);
  ASSERT_TRUE(ok) << "protoc --decode failed";
  EXPECT_NE(txt.find("bench_motion"), std::string::npos) << txt;
  EXPECT_NE(txt.find("insertion_delta_counts: -500"), std::string::npos) << txt;
  EXPECT_NE(txt.find("twist_delta_counts: 64"), std::string::npos) << txt;
  EXPECT_NE(txt.find("samples: 10"), std::string::npos) << txt;
}

}  // namespace
}  // namespace cathlab::wire
