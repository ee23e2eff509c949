// the simulated rig's device core, without a pty: commands in, messages out
#include "cathlab/rig/sim_device.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace cathlab::rig {
namespace {

wire::HostCommand cmd(pb_size_t tag) {
  wire::HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = tag;
  return c;
}

struct Collect {
  std::vector<wire::DeviceMessage> msgs;
  EmitFn fn() {
    return [this](const wire::DeviceMessage& m) { msgs.push_back(m); };
  }
};

TEST(SimDevice, AnswersRequestInfo) {
  SimDevice d;
  Collect c;
  d.on_command(cmd(cathlab_rig_HostCommand_request_info_tag), 0, c.fn());
  ASSERT_EQ(c.msgs.size(), 1u);
  ASSERT_EQ(c.msgs[0].which_body, cathlab_rig_DeviceMessage_info_tag);
  EXPECT_EQ(c.msgs[0].body.info.protocol_version, static_cast<std::uint32_t>(cathlab_rig_Protocol_PROTOCOL_VERSION));
  EXPECT_STREQ(c.msgs[0].body.info.board_id, "cathlab-sim");
  EXPECT_FALSE(c.msgs[0].body.info.streaming);
}

TEST(SimDevice, StreamsOnlyAfterStartWithConsecutiveSeq) {
  SimDevice d;
  Collect c;
  d.sample(0, c.fn());
  EXPECT_TRUE(c.msgs.empty());
  d.on_command(cmd(cathlab_rig_HostCommand_start_stream_tag), 0, c.fn());
  for (int k = 0; k < 5; ++k) d.sample(static_cast<TimeUs>(k) * 1000, c.fn());
  ASSERT_EQ(c.msgs.size(), 5u);
  for (std::uint32_t k = 0; k < 5; ++k) EXPECT_EQ(c.msgs[k].body.frame.seq, k);
  d.on_command(cmd(cathlab_rig_HostCommand_stop_stream_tag), 0, c.fn());
  d.sample(6000, c.fn());
  EXPECT_EQ(c.msgs.size(), 5u);
}

TEST(SimDevice, SetRateInRangeOnlyAndFlagsRejects) {
  SimDevice d;
  Collect c;
  auto r = cmd(cathlab_rig_HostCommand_set_rate_tag);
  r.body.set_rate.rate_hz = 250;
  d.on_command(r, 0, c.fn());
  EXPECT_EQ(d.rate_hz(), 250u);
  EXPECT_EQ(d.period_us(), 4000u);
  r.body.set_rate.rate_hz = 1;  // below min_rate_hz
  d.on_command(r, 0, c.fn());
  EXPECT_EQ(d.rate_hz(), 250u);
  EXPECT_TRUE(d.status() & cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED);
  d.on_command(cmd(cathlab_rig_HostCommand_clear_status_tag), 0, c.fn());
  EXPECT_EQ(d.status(), 0u);
}

TEST(SimDevice, BenchMotionSpreadsOverSamplesAndWrapsCounters) {
  SimDevice d;
  Collect c;
  d.on_command(cmd(cathlab_rig_HostCommand_start_stream_tag), 0, c.fn());
  auto b = cmd(cathlab_rig_HostCommand_bench_motion_tag);
  b.body.bench_motion.insertion_delta_counts = 1000;
  b.body.bench_motion.twist_delta_counts = -10;
  b.body.bench_motion.samples = 4;
  d.on_command(b, 0, c.fn());
  for (int k = 0; k < 6; ++k) d.sample(static_cast<TimeUs>(k) * 1000, c.fn());
  ASSERT_EQ(c.msgs.size(), 6u);
  EXPECT_EQ(c.msgs[0].body.frame.insertion_counts, 250);
  EXPECT_EQ(c.msgs[3].body.frame.insertion_counts, 1000);
  EXPECT_EQ(c.msgs[5].body.frame.insertion_counts, 1000);
  EXPECT_EQ(c.msgs[5].body.frame.twist_counts, -10);
  // counters wrap mod 2^32 like the firmware's
  d.move(std::int64_t{1} << 32, 0);
  d.sample(7000, c.fn());
  EXPECT_EQ(c.msgs.back().body.frame.insertion_counts, 1000);
}

TEST(SimDevice, LatchesIndexPulses) {
  SimDevice d;  // 4096 counts per rev
  Collect c;
  d.on_command(cmd(cathlab_rig_HostCommand_start_stream_tag), 0, c.fn());
  d.move(4000, 0);
  d.sample(0, c.fn());
  EXPECT_FALSE(c.msgs.back().body.frame.inputs & cathlab_rig_InputBit_INPUT_INSERTION_INDEX);
  d.move(200, 0);
  d.sample(1000, c.fn());
  EXPECT_TRUE(c.msgs.back().body.frame.inputs & cathlab_rig_InputBit_INPUT_INSERTION_INDEX);
  EXPECT_EQ(c.msgs.back().body.frame.insertion_index_counts, 4096);
  d.sample(2000, c.fn());
  EXPECT_FALSE(c.msgs.back().body.frame.inputs & cathlab_rig_InputBit_INPUT_INSERTION_INDEX);
}

TEST(SimDevice, PingPongAndZero) {
  SimDevice d;
  Collect c;
  auto p = cmd(cathlab_rig_HostCommand_ping_tag);
  p.body.ping.token = 77;
  d.on_command(p, 1234, c.fn());
  ASSERT_EQ(c.msgs.size(), 1u);
  EXPECT_EQ(c.msgs[0].body.pong.token, 77u);
  EXPECT_EQ(c.msgs[0].body.pong.t_us, 1234u);
  d.move(50, 60);
  auto z = cmd(cathlab_rig_HostCommand_zero_tag);
  z.body.zero.axis = cathlab_rig_Axis_AXIS_INSERTION;
  d.on_command(z, 0, c.fn());
  EXPECT_EQ(d.insertion().raw, 0);
  EXPECT_EQ(d.twist().raw, 60);
}

TEST(SimDevice, GarbageBytesSetCommandRejected) {
  SimDevice d;
  Collect c;
  const std::uint8_t junk[] = {0x00, 0x05, 0x01, 0x02, 0x03, 0x04, 0x00};
  d.feed(junk, sizeof junk, 0, c.fn());
  EXPECT_TRUE(c.msgs.empty());
  EXPECT_TRUE(d.status() & cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED);
}

TEST(SimDevice, RealBoardsRejectBenchMotion) {
  SimDeviceConfig cfg;
  cfg.accepts_bench_motion = false;
  SimDevice d(cfg);
  Collect c;
  auto b = cmd(cathlab_rig_HostCommand_bench_motion_tag);
  b.body.bench_motion.insertion_delta_counts = 5;
  d.on_command(b, 0, c.fn());
  EXPECT_EQ(d.insertion().raw, 0);
  EXPECT_TRUE(d.status() & cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED);
}

TEST(SimDevice, ConfigErrorsNameTheField) {
  SimDeviceConfig cfg;
  cfg.rate_hz = 5;
  try {
    SimDevice d(cfg);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rate_hz"), std::string::npos);
  }
}

}  // namespace
}  // namespace cathlab::rig
