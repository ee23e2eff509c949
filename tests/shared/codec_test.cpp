#include "cathlab/wire/codec.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <vector>

#include "cathlab/wire/protocol_version.hpp"

namespace cathlab::wire {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes framed(const DeviceMessage& m) {
  Bytes out(kMaxDeviceFrameBytes);
  const std::size_t n = encode_device_message(m, out.data(), out.size());
  EXPECT_GT(n, 0u);
  out.resize(n);
  return out;
}

Bytes framed(const HostCommand& c) {
  Bytes out(kMaxHostFrameBytes);
  const std::size_t n = encode_host_command(c, out.data(), out.size());
  EXPECT_GT(n, 0u);
  out.resize(n);
  return out;
}

template <class Decoder, class Msg>
std::vector<Msg> decode_all(Decoder& d, const Bytes& bytes) {
  std::vector<Msg> out;
  const std::uint8_t start = kDelimiter;
  d.feed(&start, 1, [](const Msg&) {});
  d.feed(bytes.data(), bytes.size(), [&](const Msg& m) { out.push_back(m); });
  return out;
}

DeviceMessage extreme_frame() {
  DeviceMessage m = cathlab_rig_DeviceMessage_init_zero;
  m.which_body = cathlab_rig_DeviceMessage_frame_tag;
  auto& f = m.body.frame;
  f.seq = std::numeric_limits<std::uint32_t>::max();
  f.t_us = std::numeric_limits<std::uint64_t>::max();
  f.insertion_counts = std::numeric_limits<std::int32_t>::min();
  f.twist_counts = std::numeric_limits<std::int32_t>::max();
  f.inputs = cathlab_rig_InputBit_INPUT_PEDAL_FLUORO | cathlab_rig_InputBit_INPUT_TWIST_INDEX;
  f.status = 0xFFFFFFFFu;
  f.sample_period_us = 250;
  f.insertion_index_counts = -123456;
  f.twist_index_counts = 654321;
  return m;
}

TEST(Codec, RigFrameRoundTripsAtExtremes) {
  const DeviceMessage m = extreme_frame();
  DeviceMessageDecoder d;
  const auto got = decode_all<DeviceMessageDecoder, DeviceMessage>(d, framed(m));
  ASSERT_EQ(got.size(), 1u);
  ASSERT_EQ(got[0].which_body, cathlab_rig_DeviceMessage_frame_tag);
  const auto& a = got[0].body.frame;
  const auto& b = m.body.frame;
  EXPECT_EQ(a.seq, b.seq);
  EXPECT_EQ(a.t_us, b.t_us);
  EXPECT_EQ(a.insertion_counts, b.insertion_counts);
  EXPECT_EQ(a.twist_counts, b.twist_counts);
  EXPECT_EQ(a.inputs, b.inputs);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.sample_period_us, b.sample_period_us);
  EXPECT_EQ(a.insertion_index_counts, b.insertion_index_counts);
  EXPECT_EQ(a.twist_index_counts, b.twist_index_counts);
  // the bounded size from rig.options really is the maximum
  std::uint8_t payload[kMaxDevicePayload];
  EXPECT_LE(encode_payload(m, payload, sizeof payload), cathlab_rig_RigFrame_size + 2u);
}

TEST(Codec, DeviceInfoAndPongRoundTrip) {
  DeviceMessage info = cathlab_rig_DeviceMessage_init_zero;
  info.which_body = cathlab_rig_DeviceMessage_info_tag;
  auto& i = info.body.info;
  i.protocol_version = kProtocolVersion;
  // both strings at their bound (rig.options max_size, which counts the terminator)
  static_assert(sizeof i.firmware_version == 16 && sizeof i.board_id == 24);
  const char kVersion[] = "0.1.0-longest16";          // 15 characters + terminator = 16
  const char kBoard[] = "cathlab-f411-blackpill-";    // 23 characters + terminator = 24
  static_assert(sizeof kVersion == sizeof i.firmware_version && sizeof kBoard == sizeof i.board_id);
  std::memcpy(i.firmware_version, kVersion, sizeof kVersion);
  std::memcpy(i.board_id, kBoard, sizeof kBoard);
  i.insertion_counts_per_rev = 4096;
  i.twist_counts_per_rev = 2400;
  i.sample_rate_hz = 1000;
  i.min_rate_hz = 100;
  i.max_rate_hz = 4000;
  i.device_uid = 0xDEADBEEF;
  i.status = cathlab_rig_StatusBit_STATUS_WATCHDOG_RESET;
  i.streaming = true;
  i.insertion_wheel_diameter_um = 20000;
  i.twist_sleeve_teeth = 40;
  i.twist_encoder_teeth = 24;

  DeviceMessage pong = cathlab_rig_DeviceMessage_init_zero;
  pong.which_body = cathlab_rig_DeviceMessage_pong_tag;
  pong.body.pong.token = 77;
  pong.body.pong.t_us = 123456789;

  Bytes stream = framed(info);
  const Bytes p = framed(pong);
  stream.insert(stream.end(), p.begin(), p.end());
  DeviceMessageDecoder d;
  const auto got = decode_all<DeviceMessageDecoder, DeviceMessage>(d, stream);
  ASSERT_EQ(got.size(), 2u);
  ASSERT_EQ(got[0].which_body, cathlab_rig_DeviceMessage_info_tag);
  EXPECT_EQ(got[0].body.info.protocol_version, kProtocolVersion);
  EXPECT_STREQ(got[0].body.info.firmware_version, "0.1.0-longest16");
  EXPECT_STREQ(got[0].body.info.board_id, kBoard);
  EXPECT_EQ(got[0].body.info.twist_counts_per_rev, 2400u);
  EXPECT_EQ(got[0].body.info.device_uid, 0xDEADBEEFu);
  EXPECT_TRUE(got[0].body.info.streaming);
  EXPECT_EQ(got[0].body.info.insertion_wheel_diameter_um, 20000u);
  EXPECT_EQ(got[0].body.info.twist_sleeve_teeth, 40u);
  EXPECT_EQ(got[0].body.info.twist_encoder_teeth, 24u);
  ASSERT_EQ(got[1].which_body, cathlab_rig_DeviceMessage_pong_tag);
  EXPECT_EQ(got[1].body.pong.token, 77u);
  EXPECT_EQ(got[1].body.pong.t_us, 123456789u);
}

TEST(Codec, EveryHostCommandRoundTrips) {
  std::vector<HostCommand> cmds;
  auto add = [&](pb_size_t tag) {
    HostCommand c = cathlab_rig_HostCommand_init_zero;
    c.which_body = tag;
    cmds.push_back(c);
    return &cmds.back();
  };
  add(cathlab_rig_HostCommand_request_info_tag);
  add(cathlab_rig_HostCommand_set_rate_tag)->body.set_rate.rate_hz = 4000;
  add(cathlab_rig_HostCommand_zero_tag)->body.zero.axis = cathlab_rig_Axis_AXIS_TWIST;
  add(cathlab_rig_HostCommand_start_stream_tag);
  add(cathlab_rig_HostCommand_stop_stream_tag);
  add(cathlab_rig_HostCommand_ping_tag)->body.ping.token = 0xFFFFFFFFu;
  add(cathlab_rig_HostCommand_clear_status_tag);
  auto* bm = add(cathlab_rig_HostCommand_bench_motion_tag);
  bm->body.bench_motion.insertion_delta_counts = -1000000;
  bm->body.bench_motion.twist_delta_counts = 77;
  bm->body.bench_motion.samples = 250;
  bm->body.bench_motion.inputs = cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST;

  Bytes stream;
  for (const auto& c : cmds) {
    const Bytes f = framed(c);
    ASSERT_LE(f.size(), kMaxHostFrameBytes);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  HostCommandDecoder d;
  const auto got = decode_all<HostCommandDecoder, HostCommand>(d, stream);
  ASSERT_EQ(got.size(), cmds.size());
  for (std::size_t k = 0; k < cmds.size(); ++k) EXPECT_EQ(got[k].which_body, cmds[k].which_body) << k;
  EXPECT_EQ(got[1].body.set_rate.rate_hz, 4000u);
  EXPECT_EQ(got[2].body.zero.axis, cathlab_rig_Axis_AXIS_TWIST);
  EXPECT_EQ(got[5].body.ping.token, 0xFFFFFFFFu);
  EXPECT_EQ(got[7].body.bench_motion.insertion_delta_counts, -1000000);
  EXPECT_EQ(got[7].body.bench_motion.twist_delta_counts, 77);
  EXPECT_EQ(got[7].body.bench_motion.samples, 250u);
  EXPECT_EQ(got[7].body.bench_motion.inputs, static_cast<std::uint32_t>(cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST));
  EXPECT_EQ(d.stats().errors(), 0u);
}

TEST(Codec, CrcValidFrameWithBadProtobufIsRejectedByName) {
  // a well-framed payload that is not a valid message: field 1, wire type 2, length past the end
  const Bytes junk = {0x0A, 0x7F, 0x01};
  Bytes f(frame_max_encoded(junk.size()));
  f.resize(frame_encode(junk.data(), junk.size(), f.data(), f.size()));
  DeviceMessageDecoder d;
  const auto got = decode_all<DeviceMessageDecoder, DeviceMessage>(d, f);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(d.stats().protobuf, 1u);
  EXPECT_EQ(d.stats().frames.frames_ok, 1u);
}

TEST(Codec, MessageWithoutBodyIsRejected) {
  const Bytes empty;  // a valid, empty protobuf message: no oneof member set
  Bytes f(frame_max_encoded(0));
  f.resize(frame_encode(empty.data(), 0, f.data(), f.size()));
  HostCommandDecoder d;
  const auto got = decode_all<HostCommandDecoder, HostCommand>(d, f);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(d.stats().no_body, 1u);
  EXPECT_STREQ(decode_error_name(DecodeError::kNoBody), "message has no body");
}

TEST(Codec, DecoderRecoversAfterGarbageBetweenMessages) {
  const DeviceMessage m = extreme_frame();
  Bytes stream = framed(m);
  const Bytes garbage = {0x13, 0x37, 0x00, 0xFF, 0x01, 0x02, 0x00, 0x00, 0x55};
  stream.insert(stream.end(), garbage.begin(), garbage.end());
  stream.push_back(kDelimiter);
  const Bytes again = framed(m);
  stream.insert(stream.end(), again.begin(), again.end());
  DeviceMessageDecoder d;
  const auto got = decode_all<DeviceMessageDecoder, DeviceMessage>(d, stream);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].body.frame.twist_counts, m.body.frame.twist_counts);
  EXPECT_GE(d.stats().errors(), 2u);
}

TEST(Codec, EncoderRejectsBufferThatIsTooSmall) {
  const DeviceMessage m = extreme_frame();
  std::uint8_t small[10];
  EXPECT_EQ(encode_device_message(m, small, sizeof small), 0u);
}

TEST(ProtocolVersion, HostRefusesUnknownDeviceVersionsClearly) {
  EXPECT_EQ(check_protocol_version(kProtocolVersion), VersionCheck::kOk);
  EXPECT_EQ(check_protocol_version(kProtocolVersion + 1), VersionCheck::kDeviceTooNew);
  EXPECT_EQ(check_protocol_version(0), VersionCheck::kDeviceTooOld);
  EXPECT_NE(std::strstr(version_check_message(VersionCheck::kDeviceTooNew), "update cathlab"), nullptr);
}

}  // namespace
}  // namespace cathlab::wire
