// app: the firmware logic end to end on the fake board — commands in, frames out
#include "cathlab_fw/app.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "cathlab/wire/framing.hpp"
#include "fake_board.hpp"

using namespace cathlab::fw;

namespace {

class AppTest : public ::testing::Test {
 protected:
  void SetUp() override { fake::reset(); }
  void boot() {
    app_.init();
    boot_ = host_.drain();
  }
  // one timer tick followed by one main-loop pass
  void step() {
    fake::board().tick();
    app_.poll();
  }
  fake::Decoded run(int ticks) {
    for (int i = 0; i < ticks; ++i) step();
    return host_.drain();
  }
  void command(const cathlab_rig_HostCommand& c) {
    host_.send(c);
    app_.poll();
  }
  App app_;
  fake::Host host_;
  fake::Decoded boot_;
};

}  // namespace

TEST_F(AppTest, BootAnnouncesInfoAndSamplesAtTheDefaultRate) {
  fake::board().uid = 0xCAFEF00Du;
  boot();
  ASSERT_EQ(boot_.infos.size(), 1u);
  const auto& i = boot_.infos[0];
  EXPECT_EQ(i.protocol_version, 1u);
  EXPECT_STREQ(i.board_id, "fake");
  EXPECT_EQ(i.insertion_counts_per_rev, 2000u);
  EXPECT_EQ(i.twist_counts_per_rev, 4096u);
  EXPECT_EQ(i.sample_rate_hz, kDefaultRateHz);
  EXPECT_EQ(i.min_rate_hz, 100u);
  EXPECT_EQ(i.max_rate_hz, 4000u);
  EXPECT_EQ(i.device_uid, 0xCAFEF00Du);
  EXPECT_FALSE(i.streaming);
  EXPECT_EQ(fake::board().period_us, 1000u);
  // sampling runs (accumulation, watchdog) but no frames until start_stream
  const auto d = run(5);
  EXPECT_TRUE(d.frames.empty());
  EXPECT_EQ(app_.ticks_processed(), 5u);
}

TEST_F(AppTest, FramesCarrySeqTimeCountsInputsAndPeriod) {
  boot();
  command(fake::cmd_start());
  auto d = host_.drain();
  ASSERT_EQ(d.infos.size(), 1u);  // DeviceInfo on start
  EXPECT_TRUE(d.infos[0].streaming);
  for (int k = 1; k <= 10; ++k) {
    fake::board().raw[kInsertion] = static_cast<std::uint32_t>(7 * k);
    fake::board().raw[kTwist] = static_cast<std::uint32_t>(-3 * k) & 0xFFFFu;
    step();
  }
  d = host_.drain();
  ASSERT_EQ(d.frames.size(), 10u);
  for (std::size_t n = 0; n < d.frames.size(); ++n) {
    const auto& f = d.frames[n];
    EXPECT_EQ(f.seq, n);
    EXPECT_EQ(f.t_us, 1000u * (n + 1));
    EXPECT_EQ(f.sample_period_us, 1000u);
    EXPECT_EQ(f.insertion_counts, 7 * static_cast<int>(n + 1));
    EXPECT_EQ(f.twist_counts, -3 * static_cast<int>(n + 1));
    EXPECT_EQ(f.status, 0u);
  }
  // stop: no more frames, seq continues after a restart without a gap
  command(fake::cmd_stop());
  EXPECT_TRUE(run(3).frames.empty());
  command(fake::cmd_start());
  d = run(2);
  ASSERT_EQ(d.frames.size(), 2u);
  EXPECT_EQ(d.frames[0].seq, 10u);
}

TEST_F(AppTest, SixteenBitCountersWrapInBothDirections) {
  boot();
  command(fake::cmd_start());
  host_.drain();
  std::int64_t truth = 0;
  std::vector<std::int64_t> expect;
  for (int k = 0; k < 60; ++k) {
    truth += k < 20 ? 16000 : -16000;  // < 2^14 per period: ~5 wraps up, then ~10 down through zero
    fake::board().raw[kInsertion] = static_cast<std::uint32_t>(truth);  // board keeps 16 bits
    fake::board().raw[kTwist] = static_cast<std::uint32_t>(-truth);
    step();
    expect.push_back(truth);
  }
  const auto d = host_.drain();
  ASSERT_EQ(d.frames.size(), expect.size());
  for (std::size_t n = 0; n < expect.size(); ++n) {
    EXPECT_EQ(d.frames[n].insertion_counts, static_cast<std::int32_t>(expect[n])) << n;
    EXPECT_EQ(d.frames[n].twist_counts, static_cast<std::int32_t>(-expect[n])) << n;
  }
  EXPECT_EQ(d.frames.back().insertion_counts, 20 * 16000 - 40 * 16000);
  EXPECT_EQ(d.frames.back().status, 0u);
}

TEST_F(AppTest, ImplausibleJumpRaisesEncoderError) {
  boot();
  command(fake::cmd_start());
  fake::board().raw[kTwist] = 0x4000u;  // 2^14 counts in one period on a 16-bit counter
  const auto d = run(2);
  ASSERT_EQ(d.frames.size(), 2u);
  EXPECT_NE(d.frames[0].status & cathlab_rig_StatusBit_STATUS_ENCODER_ERROR, 0u);
  EXPECT_NE(d.frames[1].status & cathlab_rig_StatusBit_STATUS_ENCODER_ERROR, 0u);  // sticky
}

TEST_F(AppTest, IndexPulseLatchesCountsAndFlagsOneFrame) {
  fake::board().raw[kInsertion] = 0xFFF0u;
  boot();
  command(fake::cmd_start());
  host_.drain();
  // between two samples the counter goes 0xFFF0 -> 0x0020 (+48) and the index latched at 0xFFFC
  fake::board().raw[kInsertion] = 0x0020u;
  fake::board().index[kInsertion] = true;
  fake::board().index_raw[kInsertion] = 0xFFFCu;
  auto d = run(3);
  ASSERT_EQ(d.frames.size(), 3u);
  EXPECT_EQ(d.frames[0].insertion_counts, 48);
  EXPECT_EQ(d.frames[0].inputs & cathlab_rig_InputBit_INPUT_INSERTION_INDEX, cathlab_rig_InputBit_INPUT_INSERTION_INDEX);
  EXPECT_EQ(d.frames[0].insertion_index_counts, 12);
  EXPECT_EQ(d.frames[1].inputs & cathlab_rig_InputBit_INPUT_INSERTION_INDEX, 0u);  // an event, once
  EXPECT_EQ(d.frames[1].insertion_index_counts, 12);  // the latched position stays
  EXPECT_EQ(d.frames[0].inputs & cathlab_rig_InputBit_INPUT_TWIST_INDEX, 0u);
  // zero moves the index position with the origin
  command(fake::cmd_zero(cathlab_rig_Axis_AXIS_INSERTION));
  d = run(1);
  EXPECT_EQ(d.frames[0].insertion_counts, 0);
  EXPECT_EQ(d.frames[0].insertion_index_counts, 12 - 48);
}

TEST_F(AppTest, IndexSurvivesADroppedFrame) {
  boot();
  command(fake::cmd_start());
  host_.drain();
  fake::board().tx_capacity = 0;  // the frame with the index event cannot be sent
  fake::board().index[kTwist] = true;
  fake::board().index_raw[kTwist] = 5;
  step();
  fake::board().tx_capacity = 4096;
  const auto d = run(1);
  ASSERT_EQ(d.frames.size(), 1u);
  EXPECT_EQ(d.frames[0].seq, 1u);  // frame 0 was dropped: a gap
  EXPECT_NE(d.frames[0].inputs & cathlab_rig_InputBit_INPUT_TWIST_INDEX, 0u);
  EXPECT_NE(d.frames[0].status & cathlab_rig_StatusBit_STATUS_TX_DROPPED, 0u);
}

TEST_F(AppTest, PedalsAreDebouncedAtTheSampleRate) {
  boot();
  command(fake::cmd_start());
  host_.drain();
  fake::board().inputs = cathlab_rig_InputBit_INPUT_PEDAL_FLUORO;
  auto d = run(6);  // 1 kHz: accepted on the 5th sample
  ASSERT_EQ(d.frames.size(), 6u);
  for (int n = 0; n < 4; ++n) EXPECT_EQ(d.frames[n].inputs, 0u) << n;
  EXPECT_EQ(d.frames[4].inputs, static_cast<std::uint32_t>(cathlab_rig_InputBit_INPUT_PEDAL_FLUORO));
  // a 3-sample bounce on the other pedal does not show
  fake::board().inputs |= cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST;
  run(3);
  fake::board().inputs &= ~static_cast<std::uint32_t>(cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST);
  d = run(10);
  for (const auto& f : d.frames) EXPECT_EQ(f.inputs & cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST, 0u);
}

TEST_F(AppTest, RateChangesTakeEffectAtTheNextTickAcrossTheRange) {
  boot();
  command(fake::cmd_start());
  host_.drain();
  std::uint64_t t_prev = fake::board().now_us;
  std::uint32_t expect_period = 1000;
  for (std::uint32_t hz : {100u, 4000u, 250u, 3000u, 1000u, 2000u, 4000u}) {
    command(fake::cmd_rate(hz));
    const auto d = run(30);
    ASSERT_EQ(d.frames.size(), 30u) << hz;
    // the timer interrupt arms the new period at the next tick, so the period running then and
    // the one after it keep the old length; from the third tick on, the new one applies
    EXPECT_EQ(d.frames[0].sample_period_us, expect_period) << hz;
    EXPECT_EQ(d.frames[1].sample_period_us, expect_period) << hz;
    expect_period = period_of_rate(hz);
    for (std::size_t n = 0; n < d.frames.size(); ++n) {
      const auto& f = d.frames[n];
      if (n > 1) {
        EXPECT_EQ(f.sample_period_us, expect_period) << hz;
      }
      EXPECT_EQ(f.t_us - t_prev, f.sample_period_us) << hz << " frame " << n;
      t_prev = f.t_us;
    }
    EXPECT_EQ(app_.rate_hz(), hz);
    EXPECT_EQ(d.frames.back().status, 0u);
  }
  command(fake::cmd_info());
  EXPECT_EQ(host_.drain().infos.at(0).sample_rate_hz, 4000u);
}

TEST_F(AppTest, OutOfRangeRateIsRejectedAndStreamGoesOn) {
  boot();
  command(fake::cmd_start());
  for (std::uint32_t hz : {0u, 99u, 4001u, 1000000u}) {
    command(fake::cmd_rate(hz));
    const auto d = run(2);
    ASSERT_EQ(d.frames.size(), 2u);
    EXPECT_EQ(d.frames[1].sample_period_us, 1000u);
    EXPECT_NE(d.frames[1].status & cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED, 0u);
  }
  EXPECT_EQ(app_.commands_rejected(), 4u);
  command(fake::cmd_clear());
  const auto d = run(1);
  EXPECT_EQ(d.frames.at(0).status, 0u);
}

TEST_F(AppTest, GarbageAndTruncatedCommandsNeverStopTheStream) {
  boot();
  command(fake::cmd_start());
  host_.drain();
  std::mt19937 rng(6);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uint32_t expect_seq = 0;
  std::uint32_t pongs = 0;
  for (int round = 0; round < 200; ++round) {
    std::vector<std::uint8_t> junk;
    switch (round % 4) {
      case 0:  // random bytes with delimiters sprinkled in
        for (int i = 0; i < 40; ++i) junk.push_back(static_cast<std::uint8_t>(byte(rng)));
        junk.push_back(0);
        break;
      case 1: {  // a good frame cut short, then a delimiter
        std::uint8_t buf[64];
        const auto n = cathlab::wire::encode_host_command(fake::cmd_rate(100), buf, sizeof buf);
        junk.assign(buf, buf + n / 2);
        junk.push_back(0);
        break;
      }
      case 2: {  // a good frame with one flipped bit
        std::uint8_t buf[64];
        const auto n = cathlab::wire::encode_host_command(fake::cmd_stop(), buf, sizeof buf);
        junk.assign(buf, buf + n);
        junk[static_cast<std::size_t>(byte(rng)) % (n - 1)] ^= static_cast<std::uint8_t>(1u << (byte(rng) % 8));
        break;
      }
      case 3:  // a huge run without delimiter (oversize)
        for (int i = 0; i < 300; ++i) junk.push_back(static_cast<std::uint8_t>(1 + byte(rng) % 255));
        junk.push_back(0);
        break;
    }
    host_.send_bytes(junk);
    // a good ping right after the junk is still understood
    command(fake::cmd_ping(static_cast<std::uint32_t>(round)));
    const auto d = run(1);
    ASSERT_EQ(d.frames.size(), 1u) << "round " << round;
    EXPECT_EQ(d.frames[0].seq, expect_seq++);
    EXPECT_EQ(d.frames[0].sample_period_us, 1000u) << "a corrupted set_rate got through";
    for (const auto& p : d.pongs) EXPECT_EQ(p.token, static_cast<std::uint32_t>(round));
    pongs += static_cast<std::uint32_t>(d.pongs.size());
  }
  EXPECT_EQ(pongs, 200u);
  EXPECT_TRUE(app_.streaming());
  EXPECT_GE(app_.commands_rejected(), 150u);  // every truncated, flipped and oversize frame at least
  EXPECT_EQ(app_.rate_hz(), kDefaultRateHz);
}

TEST_F(AppTest, ClearStatusAfterGarbageInTheSameBatchClears) {
  boot();
  // a host connecting mid-boot: the tail of a frame, then its own delimiter, then clear_status,
  // all read by one poll — the flag belongs before the clear in byte order
  host_.send_bytes({0x05, 0x33, 0x17, 0x00});
  host_.send(fake::cmd_clear());
  app_.poll();
  EXPECT_EQ(app_.commands_rejected(), 1u);
  EXPECT_EQ(app_.status().bits(), 0u);
  command(fake::cmd_start());
  EXPECT_EQ(host_.drain().infos.at(0).status, 0u);
}

TEST_F(AppTest, BytesSplitAcrossPollsAssembleOneCommand) {
  boot();
  std::uint8_t buf[64];
  buf[0] = 0;
  const auto n = 1 + cathlab::wire::encode_host_command(fake::cmd_ping(77), buf + 1, sizeof buf - 1);
  for (std::size_t i = 0; i < n; ++i) {
    host_.send_bytes({buf[i]});
    app_.poll();
  }
  const auto d = host_.drain();
  ASSERT_EQ(d.pongs.size(), 1u);
  EXPECT_EQ(d.pongs[0].token, 77u);
  EXPECT_EQ(app_.commands_rejected(), 0u);
}

TEST_F(AppTest, UnknownBodyAndBadArgumentsAreRejected) {
  boot();
  host_.send(fake::cmd_info());  // leading delimiter
  app_.poll();
  // a HostCommand with only an unknown field (number 15, varint 1): decodes, no body
  const std::uint8_t payload[] = {0x78, 0x01};
  std::uint8_t buf[32];
  const auto n = cathlab::wire::frame_encode(payload, sizeof payload, buf, sizeof buf);
  host_.send_bytes(std::vector<std::uint8_t>(buf, buf + n));
  app_.poll();
  EXPECT_EQ(app_.commands_rejected(), 1u);
  command(fake::cmd_zero(cathlab_rig_Axis_AXIS_NONE));
  EXPECT_EQ(app_.commands_rejected(), 2u);
  command(fake::cmd_bench(10, 10, 1));  // not a bench board
  EXPECT_EQ(app_.commands_rejected(), 3u);
  command(fake::cmd_info());
  const auto d = host_.drain();
  ASSERT_FALSE(d.infos.empty());
  EXPECT_NE(d.infos.back().status & cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED, 0u);
}

TEST_F(AppTest, ZeroOneAxisOrBoth) {
  boot();
  command(fake::cmd_start());
  fake::board().raw[kInsertion] = 100;
  fake::board().raw[kTwist] = 200;
  run(1);
  command(fake::cmd_zero(cathlab_rig_Axis_AXIS_TWIST));
  auto d = run(1);
  EXPECT_EQ(d.frames.at(0).insertion_counts, 100);
  EXPECT_EQ(d.frames.at(0).twist_counts, 0);
  fake::board().raw[kTwist] = 190;
  command(fake::cmd_zero(cathlab_rig_Axis_AXIS_BOTH));
  d = run(1);
  EXPECT_EQ(d.frames.at(0).insertion_counts, 0);
  EXPECT_EQ(d.frames.at(0).twist_counts, -10);  // the move since the zero command still counts
}

TEST_F(AppTest, PingAnswersWithTokenAndDeviceTime) {
  boot();
  run(3);
  command(fake::cmd_ping(0xDEADBEEFu));
  const auto d = host_.drain();
  ASSERT_EQ(d.pongs.size(), 1u);
  EXPECT_EQ(d.pongs[0].token, 0xDEADBEEFu);
  EXPECT_EQ(d.pongs[0].t_us, 3000u);
}

// a host whose deframer is mid-frame (it joined the line during a frame, or noise ate a
// delimiter) must still decode a reply: DeviceInfo and Pong are led by a delimiter (boot too)
TEST_F(AppTest, RepliesAreLedByADelimiterSoAHostMidFrameDecodesThem) {
  app_.init();
  ASSERT_FALSE(fake::board().tx.empty());
  EXPECT_EQ(fake::board().tx.front(), 0x00);  // boot: delimiter, then DeviceInfo
  boot_ = host_.drain();
  ASSERT_EQ(boot_.infos.size(), 1u);
  for (const auto& c : {fake::cmd_info(), fake::cmd_ping(77)}) {
    host_.send(c);
    app_.poll();
    const std::vector<std::uint8_t> reply = fake::board().tx;
    host_.drain();
    ASSERT_GT(reply.size(), 2u);
    EXPECT_EQ(reply.front(), 0x00);
    // a fresh decoder that has seen the first bytes of some frame (no delimiter yet)
    cathlab::wire::DeviceMessageDecoder mid;
    const std::uint8_t junk[] = {0x00, 0x07, 0x31, 0x42};
    int got = 0;
    mid.feed(junk, sizeof junk, [&](const cathlab_rig_DeviceMessage&) { ++got; });
    mid.feed(reply.data(), reply.size(), [&](const cathlab_rig_DeviceMessage& m) {
      ++got;
      EXPECT_NE(m.which_body, cathlab_rig_DeviceMessage_frame_tag);
    });
    EXPECT_EQ(got, 1);
  }
  // frames follow each other with no extra delimiter (the previous frame's ends them)
  host_.send(fake::cmd_start());
  app_.poll();
  host_.drain();
  step();
  const std::vector<std::uint8_t> frame = fake::board().tx;
  ASSERT_GT(frame.size(), 2u);
  EXPECT_NE(frame.front(), 0x00);
  EXPECT_EQ(frame.back(), 0x00);
}

TEST_F(AppTest, MissedTicksShowAsSeqGapAndSampleOverrun) {
  boot();
  command(fake::cmd_start());
  host_.drain();
  run(2);
  // the main loop stalls for 12 ticks: the queue keeps 8, the rest are counted as missed
  for (int i = 0; i < 12; ++i) fake::board().tick();
  app_.poll();
  const auto d = host_.drain();
  ASSERT_EQ(d.frames.size(), App::kSnapshotQueue);
  for (std::size_t n = 0; n < App::kSnapshotQueue; ++n) EXPECT_EQ(d.frames[n].seq, 2u + n);
  auto e = run(1);
  ASSERT_EQ(e.frames.size(), 1u);
  EXPECT_EQ(e.frames[0].seq, 2u + 12u + 0u);  // 4 ticks were never sampled: seq jumps over them
  EXPECT_NE(e.frames[0].status & cathlab_rig_StatusBit_STATUS_SAMPLE_OVERRUN, 0u);
  EXPECT_EQ(app_.status().count(Fault::kSampleOverrun), 4u);
}

TEST_F(AppTest, FullTxRingDropsFramesNotTheStream) {
  boot();
  command(fake::cmd_start());
  host_.drain();
  fake::board().tx_capacity = 5;  // smaller than any frame
  run(5);
  fake::board().tx_capacity = 4096;
  const auto d = run(1);
  ASSERT_EQ(d.frames.size(), 1u);
  EXPECT_EQ(d.frames[0].seq, 5u);
  EXPECT_NE(d.frames[0].status & cathlab_rig_StatusBit_STATUS_TX_DROPPED, 0u);
  EXPECT_EQ(app_.status().count(Fault::kTxDropped), 5u);
}

TEST_F(AppTest, UartErrorsRaiseOverrun) {
  boot();
  command(fake::cmd_start());
  fake::board().uart_errors = 3;
  const auto d = run(1);
  EXPECT_NE(d.frames.at(0).status & cathlab_rig_StatusBit_STATUS_UART_OVERRUN, 0u);
  EXPECT_EQ(app_.status().count(Fault::kUartOverrun), 3u);
}

TEST_F(AppTest, WatchdogIsFedOnlyWhileTicksArrive) {
  boot();
  for (int i = 0; i < 5; ++i) app_.poll();
  EXPECT_EQ(fake::board().feeds, 0u);  // main loop alive, timer silent: no feed
  run(3);
  EXPECT_EQ(fake::board().feeds, 3u);
  for (int i = 0; i < 5; ++i) app_.poll();
  EXPECT_EQ(fake::board().feeds, 3u);
}

TEST_F(AppTest, WatchdogResetIsReportedUntilCleared) {
  fake::board().watchdog_reset = true;
  boot();
  EXPECT_NE(boot_.infos.at(0).status & cathlab_rig_StatusBit_STATUS_WATCHDOG_RESET, 0u);
  command(fake::cmd_start());
  auto d = run(1);
  EXPECT_NE(d.frames.at(0).status & cathlab_rig_StatusBit_STATUS_WATCHDOG_RESET, 0u);
  command(fake::cmd_clear());
  d = run(1);
  EXPECT_EQ(d.frames.at(0).status, 0u);
}

TEST_F(AppTest, BenchBoardFollowsTheInjectedTrajectoryExactly) {
  fake::board().info = {"bench", 32, {1000, 0}, true, 0, 0, 0};  // the bench source brings its own 16 bits
  boot();
  // queued before the stream starts: motion begins with the first streamed tick
  const std::int32_t seg_ins[] = {90000, -200000, 12345, 0};
  const std::int32_t seg_tw[] = {-5000, 7000, 0, 1};
  const std::uint32_t seg_n[] = {30, 40, 7, 0};
  for (int i = 0; i < 4; ++i) host_.send(fake::cmd_bench(seg_ins[i], seg_tw[i], seg_n[i]));
  app_.poll();
  EXPECT_TRUE(run(5).frames.empty());  // not streaming: the bench source holds still
  command(fake::cmd_start());
  const auto d = run(90);
  ASSERT_EQ(d.frames.size(), 90u);
  // expected trajectory, tick by tick
  std::vector<std::int64_t> ins, tw, idx;
  std::int64_t pi = 0, pt = 0, last_idx = 0;
  for (int i = 0; i < 4; ++i) {
    const std::uint32_t s = seg_n[i] == 0 ? 1 : seg_n[i];
    const std::int64_t si = pi, st = pt;
    for (std::uint32_t k = 1; k <= s; ++k) {
      const std::int64_t ni = si + static_cast<std::int64_t>(seg_ins[i]) * k / s;
      // last multiple of 1000 stepped onto
      if (ni > pi) { const std::int64_t m = (ni >= 0 ? ni / 1000 : -((-ni + 999) / 1000)) * 1000; if (m > pi) last_idx = m; }
      if (ni < pi) { const std::int64_t m = (ni >= 0 ? (ni + 999) / 1000 : -((-ni) / 1000)) * 1000; if (m < pi) last_idx = m; }
      pi = ni;
      pt = st + static_cast<std::int64_t>(seg_tw[i]) * k / s;
      ins.push_back(pi);
      tw.push_back(pt);
      idx.push_back(last_idx);
    }
  }
  for (std::size_t n = 0; n < d.frames.size(); ++n) {
    const std::size_t k = std::min(n, ins.size() - 1);
    EXPECT_EQ(d.frames[n].insertion_counts, ins[k]) << n;
    EXPECT_EQ(d.frames[n].twist_counts, tw[k]) << n;
    EXPECT_EQ(d.frames[n].insertion_index_counts, idx[k]) << n;
    EXPECT_EQ(d.frames[n].status, 0u) << n;
  }
}

// found by the fw_command fuzz target: when the boot DeviceInfo does not fit the tx ring, the
// delimiter that used to lead it was lost too, and a fresh host threw the first frame away as
// the tail of an unknown one (a counted mid-frame error)
TEST(AppBoot, FirstWriteAfterBootIsLedByADelimiterEvenIfTheAnnouncementWasDropped) {
  fake::reset();
  fake::board().tx_capacity = 20;  // too small for DeviceInfo, big enough for nothing else yet
  cathlab::fw::App app;
  fake::Host host;
  app.init();
  EXPECT_TRUE(fake::board().tx.empty());
  EXPECT_TRUE(app.status().bits() & cathlab_rig_StatusBit_STATUS_TX_DROPPED);
  fake::board().tx_capacity = 4096;
  host.send(fake::cmd_start());
  app.poll();
  for (int i = 0; i < 5; ++i) {
    fake::board().tick();
    app.poll();
  }
  ASSERT_FALSE(fake::board().tx.empty());
  EXPECT_EQ(fake::board().tx.front(), 0x00);
  const fake::Decoded d = host.drain();
  EXPECT_FALSE(d.infos.empty() && d.frames.empty());
  EXPECT_EQ(host.stats().errors(), 0u);
}
