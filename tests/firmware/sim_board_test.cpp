// sim_board: the firmware's App on the host_sim board (what the simulated rig runs), without a
// pty: commands in, messages out. The assertions of the former hand-written SimDevice, now
// against the one device core, plus what the board itself adds (32-bit counters, index latch,
// several boards in one process).
#include "cathlab_fw/sim_board.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>
#include <vector>

#include "cathlab/wire/codec.hpp"

using cathlab::fw::sim::SimBoard;
using cathlab::fw::sim::SimBoardConfig;

namespace {

cathlab_rig_HostCommand cmd(pb_size_t tag) {
  cathlab_rig_HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = tag;
  return c;
}

// a SimBoard with the host side of its uart
class Rig {
 public:
  explicit Rig(SimBoardConfig cfg = {})
      : board_(std::move(cfg), [this] { return room_; },
               [this](const std::uint8_t* p, std::size_t n) { tx_.insert(tx_.end(), p, p + n); }) {
    board_.power_on(0);
  }
  void send(const cathlab_rig_HostCommand& c) {
    std::uint8_t buf[1 + cathlab::wire::kMaxHostFrameBytes];
    buf[0] = 0;
    const std::size_t n = cathlab::wire::encode_host_command(c, buf + 1, sizeof buf - 1);
    board_.receive(buf, 1 + n);
    board_.poll(board_.next_tick_us() - board_.period_us());
  }
  void bytes(const std::vector<std::uint8_t>& b) {
    board_.receive(b.data(), b.size());
    board_.poll(0);
  }
  void ticks(int n) {
    for (int k = 0; k < n; ++k) {
      board_.tick();
      board_.poll(board_.next_tick_us() - board_.period_us());
    }
  }
  // decodes what the firmware wrote since the last call
  std::vector<cathlab_rig_DeviceMessage> take() {
    std::vector<cathlab_rig_DeviceMessage> out;
    dec_.feed(tx_.data(), tx_.size(), [&](const cathlab_rig_DeviceMessage& m) { out.push_back(m); });
    tx_.clear();
    return out;
  }
  std::vector<cathlab_rig_RigFrame> frames() {
    std::vector<cathlab_rig_RigFrame> f;
    for (const auto& m : take())
      if (m.which_body == cathlab_rig_DeviceMessage_frame_tag) f.push_back(m.body.frame);
    return f;
  }
  SimBoard& board() { return board_; }
  std::size_t room_{1 << 16};

 private:
  std::vector<std::uint8_t> tx_;
  cathlab::wire::DeviceMessageDecoder dec_;
  SimBoard board_;
};

TEST(SimBoard, BootsWithDeviceInfoAndAnswersRequestInfo) {
  Rig r;
  auto boot = r.take();
  ASSERT_EQ(boot.size(), 1u);
  ASSERT_EQ(boot[0].which_body, cathlab_rig_DeviceMessage_info_tag);
  EXPECT_FALSE(boot[0].body.info.streaming);
  r.send(cmd(cathlab_rig_HostCommand_request_info_tag));
  const auto m = r.take();
  ASSERT_EQ(m.size(), 1u);
  ASSERT_EQ(m[0].which_body, cathlab_rig_DeviceMessage_info_tag);
  EXPECT_EQ(m[0].body.info.protocol_version, static_cast<std::uint32_t>(cathlab_rig_Protocol_PROTOCOL_VERSION));
  EXPECT_STREQ(m[0].body.info.board_id, "cathlab-sim");
  EXPECT_EQ(m[0].body.info.insertion_counts_per_rev, 4096u);
  EXPECT_EQ(m[0].body.info.device_uid, 0x5100cafeu);
  EXPECT_EQ(m[0].body.info.sample_rate_hz, 1000u);
  EXPECT_FALSE(m[0].body.info.streaming);
}

TEST(SimBoard, StreamsOnlyAfterStartWithConsecutiveSeqAndDeviceTime) {
  Rig r;
  r.take();
  r.ticks(3);
  EXPECT_TRUE(r.frames().empty());
  r.send(cmd(cathlab_rig_HostCommand_start_stream_tag));
  const auto m = r.take();
  ASSERT_EQ(m.size(), 1u);  // DeviceInfo (streaming) before the first frame
  EXPECT_TRUE(m[0].body.info.streaming);
  r.ticks(5);
  const auto f = r.frames();
  ASSERT_EQ(f.size(), 5u);
  for (std::uint32_t k = 0; k < 5; ++k) {
    EXPECT_EQ(f[k].seq, k);
    EXPECT_EQ(f[k].t_us, 1000u * (4 + k));  // the 4th tick after boot is the first streamed
    EXPECT_EQ(f[k].sample_period_us, 1000u);
  }
  r.send(cmd(cathlab_rig_HostCommand_stop_stream_tag));
  r.ticks(2);
  EXPECT_TRUE(r.frames().empty());
}

TEST(SimBoard, SetRateInRangeOnlyAtATickBoundaryAndFlagsRejects) {
  Rig r;
  r.send(cmd(cathlab_rig_HostCommand_start_stream_tag));
  r.take();
  auto c = cmd(cathlab_rig_HostCommand_set_rate_tag);
  c.body.set_rate.rate_hz = 250;
  r.send(c);
  r.ticks(4);
  const auto f = r.frames();
  ASSERT_EQ(f.size(), 4u);
  // armed by the next tick, running from the tick after: two samples of the old period
  EXPECT_EQ(f[0].sample_period_us, 1000u);
  EXPECT_EQ(f[1].sample_period_us, 1000u);
  EXPECT_EQ(f[2].sample_period_us, 4000u);
  EXPECT_EQ(f[3].t_us - f[2].t_us, 4000u);
  EXPECT_EQ(r.board().period_us(), 4000u);
  c.body.set_rate.rate_hz = 10;  // below the firmware's 100 Hz
  r.send(c);
  r.ticks(1);
  auto g = r.frames();
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].sample_period_us, 4000u);
  EXPECT_NE(g[0].status & cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED, 0u);
  r.send(cmd(cathlab_rig_HostCommand_clear_status_tag));
  r.ticks(1);
  g = r.frames();
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].status, 0u);
}

TEST(SimBoard, MotionIsCountedOn32BitCountersWithIndexLatches) {
  Rig r;  // 4096 counts per rev
  r.send(cmd(cathlab_rig_HostCommand_start_stream_tag));
  r.take();
  r.board().move(4000, -10);
  r.ticks(1);
  auto f = r.frames();
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].insertion_counts, 4000);
  EXPECT_EQ(f[0].twist_counts, -10);
  EXPECT_EQ(f[0].inputs & cathlab_rig_InputBit_INPUT_INSERTION_INDEX, 0u);
  EXPECT_NE(f[0].inputs & cathlab_rig_InputBit_INPUT_TWIST_INDEX, 0u);  // crossed 0 downwards
  r.board().move(200, 0);
  r.ticks(2);
  f = r.frames();
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NE(f[0].inputs & cathlab_rig_InputBit_INPUT_INSERTION_INDEX, 0u);
  EXPECT_EQ(f[0].insertion_index_counts, 4096);
  EXPECT_EQ(f[1].inputs & cathlab_rig_InputBit_INPUT_INSERTION_INDEX, 0u);  // one frame only
  EXPECT_EQ(f[1].insertion_index_counts, 4096);
  // a 32-bit counter takes steps of a billion counts per sample (a 16-bit one could not)
  r.board().move(1000000000, 0);
  r.ticks(1);
  f = r.frames();
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].insertion_counts, 1000004200);
  EXPECT_EQ(f[0].status & cathlab_rig_StatusBit_STATUS_ENCODER_ERROR, 0u);
}

TEST(SimBoard, PingPongCarriesDeviceTimeAndZeroMovesTheOrigin) {
  Rig r;
  r.take();
  r.ticks(3);
  auto p = cmd(cathlab_rig_HostCommand_ping_tag);
  p.body.ping.token = 77;
  r.send(p);
  auto m = r.take();
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].body.pong.token, 77u);
  EXPECT_EQ(m[0].body.pong.t_us, 3000u);
  r.board().move(50, 60);
  r.ticks(1);
  auto z = cmd(cathlab_rig_HostCommand_zero_tag);
  z.body.zero.axis = cathlab_rig_Axis_AXIS_INSERTION;
  r.send(z);
  r.send(cmd(cathlab_rig_HostCommand_start_stream_tag));
  r.take();
  r.ticks(1);
  const auto f = r.frames();
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].insertion_counts, 0);
  EXPECT_EQ(f[0].twist_counts, 60);
}

TEST(SimBoard, GarbageIsFlaggedAndAFullTxRingDropsFramesNotTheStream) {
  Rig r;
  r.send(cmd(cathlab_rig_HostCommand_start_stream_tag));
  r.take();
  r.bytes({0x00, 0x05, 0x01, 0x02, 0x03, 0x04, 0x00});
  EXPECT_NE(r.board().app().status().bits() & cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED, 0u);
  r.room_ = 3;  // smaller than any frame
  r.ticks(2);
  r.room_ = 1 << 16;
  r.ticks(1);
  const auto f = r.frames();
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].seq, 2u);  // two frames dropped: the host sees a gap
  EXPECT_NE(f[0].status & cathlab_rig_StatusBit_STATUS_TX_DROPPED, 0u);
}

TEST(SimBoard, OnlyABenchBoardTakesBenchMotionAndMovesWhileStreaming) {
  auto b = cmd(cathlab_rig_HostCommand_bench_motion_tag);
  b.body.bench_motion.insertion_delta_counts = 1000;
  b.body.bench_motion.twist_delta_counts = -10;
  b.body.bench_motion.samples = 4;
  {
    Rig real;
    real.send(b);
    EXPECT_NE(real.board().app().status().bits() & cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED, 0u);
  }
  SimBoardConfig cfg;
  cfg.bench_encoder = true;
  Rig r(cfg);
  r.send(b);
  r.ticks(5);  // not streaming: the bench source holds
  r.send(cmd(cathlab_rig_HostCommand_start_stream_tag));
  r.take();
  r.ticks(6);
  const auto f = r.frames();
  ASSERT_EQ(f.size(), 6u);
  // frame n shows the trajectory after n + 1 ticks
  EXPECT_EQ(f[0].insertion_counts, 250);
  EXPECT_EQ(f[3].insertion_counts, 1000);
  EXPECT_EQ(f[5].insertion_counts, 1000);
  EXPECT_EQ(f[5].twist_counts, -10);
  EXPECT_EQ(r.board().app().status().bits(), 0u);
}

TEST(SimBoard, BoardsOnSeveralThreadsDoNotShareState) {
  auto run = [](std::int64_t step, std::int32_t* last) {
    Rig r;
    r.send(cmd(cathlab_rig_HostCommand_start_stream_tag));
    for (int k = 0; k < 2000; ++k) {
      r.board().move(step, 0);
      r.ticks(1);
    }
    const auto f = r.frames();
    *last = f.empty() ? 0 : f.back().insertion_counts;
  };
  std::int32_t a = 0, b = 0;
  std::thread ta(run, 3, &a);
  std::thread tb(run, -7, &b);
  ta.join();
  tb.join();
  EXPECT_EQ(a, 6000);
  EXPECT_EQ(b, -14000);
}

TEST(SimBoard, ConfigErrorsNameTheField) {
  SimBoardConfig cfg;
  cfg.counts_per_rev[cathlab::fw::kTwist] = 0;
  try {
    Rig r(cfg);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("counts_per_rev[twist]"), std::string::npos) << e.what();
  }
}

}  // namespace
