// link over a pty pair against the simulated rig: handshake, streaming, gaps, CRC errors,
// stalls, unplug / replug, power cycles, garbage. Every accepted sample is checked against
// what the device sent under its seq, and the tracked motion against the motion applied.
#include "cathlab/rig/link.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "cathlab/rig/motion.hpp"
#include "cathlab/rig/rig_state.hpp"
#include "cathlab/rig/sim_rig.hpp"
#include "cathlab/wire/protocol_version.hpp"
#include "rig_test_util.hpp"

namespace cathlab::rig {
namespace {

using test::wait_until;

class LinkTest : public ::testing::Test {
 protected:
  void start(SimRigConfig sc = {}, LinkConfig lc = {}) {
    sim_ = std::make_unique<SimRig>(std::move(sc));
    truth_.attach(*sim_);
    sim_->start();
    lc.open = test::sim_opener(*sim_);
    link_ = std::make_unique<Link>(std::move(lc));
    link_->start();
  }
  void TearDown() override {
    if (link_) link_->stop();
    if (sim_) sim_->stop();
  }
  // pops everything queued; counts samples that differ from the device's frame
  void drain() {
    RigSample s;
    while (link_->pop(s)) {
      if (!truth_.matches(s)) ++wrong_;
      received_.push_back(s);
      tracker_.apply(s);
      lo_ = std::min(lo_, tracker_.state().insertion_counts);
      hi_ = std::max(hi_, tracker_.state().insertion_counts);
    }
  }
  bool drain_until(const std::function<bool()>& pred, int timeout_ms = 5000) {
    return wait_until([&] {
      drain();
      return pred();
    }, timeout_ms);
  }
  bool streaming_frames(std::size_t n) {
    const std::size_t target = received_.size() + n;
    return drain_until([&] { return received_.size() >= target; });
  }
  // missing seqs between the first and last accepted sample of one epoch
  std::uint64_t missing_in(std::uint32_t epoch) const {
    std::set<std::uint32_t> seqs;
    for (const auto& s : received_) {
      if (s.epoch == epoch) seqs.insert(s.seq);
    }
    if (seqs.empty()) return 0;
    return (*seqs.rbegin() - *seqs.begin() + 1) - seqs.size();
  }

  std::unique_ptr<SimRig> sim_;
  std::unique_ptr<Link> link_;
  test::Truth truth_;
  RigTracker tracker_;
  std::vector<RigSample> received_;
  std::int64_t lo_{0};  // extremes of the tracked insertion over every sample
  std::int64_t hi_{0};
  int wrong_{0};
};

TEST_F(LinkTest, HandshakeReadsDeviceInfoAndSetsTheRate) {
  LinkConfig lc;
  lc.rate_hz = 500;
  start({}, lc);
  ASSERT_TRUE(streaming_frames(20)) << link_->stats().last_error;
  const LinkStats st = link_->stats();
  EXPECT_EQ(st.state, LinkState::kStreaming);
  ASSERT_TRUE(st.have_info);
  EXPECT_STREQ(st.info.board_id, "cathlab-sim");
  EXPECT_EQ(st.info.protocol_version, wire::kProtocolVersion);
  EXPECT_EQ(st.connects, 1u);
  EXPECT_EQ(st.handshake_failures, 0u);  // the first request_info is answered and decoded
  // the rate request took effect: later frames report a 2 ms period
  EXPECT_EQ(received_.back().sample_period_us, 2000u);
  EXPECT_EQ(wrong_, 0);
  // pings are answered: a round-trip estimate appears
  ASSERT_TRUE(drain_until([&] { return link_->stats().rtt_us > 0.0; }, 3000));
  EXPECT_GT(link_->stats().consumer_latency_us, 0.0);
}

// a port that loses the host's first set_rate on the way to the device (a UART overrun while
// the box boots, as seen with the qemu bench target), and passes everything else
class LosesFirstSetRate final : public BytePort {
 public:
  explicit LosesFirstSetRate(std::unique_ptr<BytePort> inner) : inner_(std::move(inner)) {
    const std::uint8_t d = wire::kDelimiter;
    decoder_.feed(&d, 1, [](const wire::HostCommand&) {});
  }
  IoResult read(std::uint8_t* buf, std::size_t cap, int timeout_ms) override { return inner_->read(buf, cap, timeout_ms); }
  IoResult write(const std::uint8_t* data, std::size_t n, int timeout_ms) override {
    bool set_rate = false;
    decoder_.feed(data, n, [&](const wire::HostCommand& c) { set_rate = c.which_body == cathlab_rig_HostCommand_set_rate_tag; });
    if (set_rate && lost_ == 0) {
      ++lost_;
      return {IoStatus::kOk, n};
    }
    return inner_->write(data, n, timeout_ms);
  }
  void flush_input() override { inner_->flush_input(); }
  std::string name() const override { return inner_->name(); }
  std::string last_error() const override { return inner_->last_error(); }
  static inline int lost_ = 0;

 private:
  std::unique_ptr<BytePort> inner_;
  wire::HostCommandDecoder decoder_;
};

TEST(LinkRate, ALostSetRateIsSentAgainUntilTheFramesShowTheRate) {
  SimRig sim;
  sim.start();
  LinkConfig lc;
  lc.rate_hz = 500;
  lc.open = [inner = test::sim_opener(sim)] { return std::make_unique<LosesFirstSetRate>(inner()); };
  Link link(lc);
  link.start();
  RigSample s;
  std::uint32_t period_us = 0;
  const bool reached = wait_until(
      [&] {
        while (link.pop(s)) period_us = s.sample_period_us;
        return period_us == 2000u;
      },
      3000);
  link.stop();
  sim.stop();
  EXPECT_EQ(LosesFirstSetRate::lost_, 1);
  EXPECT_TRUE(reached) << "frames still report " << period_us << " us";
}

TEST_F(LinkTest, ClearsTheStatusTheDeviceHadBeforeTheHostConnectedAndKeepsIt) {
  sim_ = std::make_unique<SimRig>();
  truth_.attach(*sim_);
  sim_->start();
  {
    // a command the simulated box (not a bench board) rejects, before any host is there
    PosixPort p(sim_->port_path());
    wire::HostCommand c = cathlab_rig_HostCommand_init_zero;
    c.which_body = cathlab_rig_HostCommand_bench_motion_tag;
    c.body.bench_motion.insertion_delta_counts = 5;
    std::uint8_t buf[1 + wire::kMaxHostFrameBytes];
    buf[0] = wire::kDelimiter;
    const std::size_t n = wire::encode_host_command(c, buf + 1, sizeof buf - 1);
    ASSERT_EQ(p.write(buf, 1 + n, 100).status, IoStatus::kOk);
    ASSERT_TRUE(wait_until([&] { return sim_->stats().commands >= 1; }));
  }
  LinkConfig lc;
  lc.open = test::sim_opener(*sim_);
  link_ = std::make_unique<Link>(lc);
  link_->start();
  ASSERT_TRUE(streaming_frames(20)) << link_->stats().last_error;
  EXPECT_EQ(link_->stats().status_at_connect, std::uint32_t{cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED});
  for (const RigSample& s : received_) ASSERT_EQ(s.status, 0u) << "seq " << s.seq;
}

TEST_F(LinkTest, StreamsMotionInPhysicalUnits) {
  start();
  ASSERT_TRUE(streaming_frames(10));
  sim_->step(12345, -678, 40);
  ASSERT_TRUE(drain_until([&] { return tracker_.state().insertion_counts == 12345; }));
  ASSERT_TRUE(drain_until([&] { return tracker_.state().twist_counts == -678; }));
  const Calibration& cal = tracker_.calibration();
  EXPECT_DOUBLE_EQ(tracker_.state().insertion.value, 12345 * cal.insertion.scale);
  EXPECT_DOUBLE_EQ(tracker_.state().twist.value, -678 * cal.twist.scale);
  EXPECT_EQ(link_->stats().lost, 0u);
  EXPECT_EQ(link_->stats().errors(), 0u);
  EXPECT_EQ(wrong_, 0);
}

TEST_F(LinkTest, RefusesADeviceWithAnUnknownProtocolVersion) {
  SimRigConfig sc;
  sc.device.protocol_version = wire::kProtocolVersion + 1;
  start(sc);
  ASSERT_TRUE(wait_until([&] { return link_->state() == LinkState::kIncompatible; }));
  const LinkStats st = link_->stats();
  EXPECT_NE(st.last_error.find("newer than this host"), std::string::npos) << st.last_error;
  EXPECT_NE(st.last_error.find("protocol " + std::to_string(wire::kProtocolVersion + 1)), std::string::npos);
  drain();
  EXPECT_TRUE(received_.empty());
}

TEST_F(LinkTest, CountsEverySequenceGap) {
  start();
  ASSERT_TRUE(streaming_frames(10));
  sim_->set_faults({0.05, 0.0, 7});
  sim_->step(5000, 3000, 300);
  ASSERT_TRUE(streaming_frames(400));
  sim_->set_faults({});
  ASSERT_TRUE(streaming_frames(20));
  const LinkStats st = link_->stats();
  EXPECT_GT(st.lost, 0u);
  // each missing frame was one the device dropped. Counted per connection: on a loaded machine
  // (ASan) the link can time out and reconnect, and frames that vanish across a reconnect are an
  // outage, not gaps of either connection (seen once: 17 lost vs 20 dropped in one range)
  const auto truth = truth_.snapshot();
  std::map<std::uint32_t, std::pair<std::uint32_t, std::uint32_t>> span;  // epoch -> first, last seq
  for (const auto& s : received_) {
    auto [it, fresh] = span.try_emplace(s.epoch, s.seq, s.seq);
    if (!fresh) it->second.second = s.seq;
  }
  std::uint64_t dropped_in_range = 0, missing = 0;
  for (const auto& [epoch, range] : span) {
    missing += missing_in(epoch);
    for (std::uint32_t q = range.first; q <= range.second; ++q) {
      // (a tx overflow — the host not reading for ~0.5 s on a loaded machine — is a drop too)
      const FrameFate f = truth.at(q).fate;
      if (f == FrameFate::kDropped || f == FrameFate::kTxOverflow) ++dropped_in_range;
    }
  }
  EXPECT_EQ(st.lost, missing) << st.connects << " connects";
  EXPECT_EQ(st.lost, dropped_in_range) << st.connects << " connects";
  EXPECT_EQ(st.errors(), 0u);
  EXPECT_EQ(wrong_, 0);
  EXPECT_EQ(tracker_.state().insertion_counts, 5000);
  EXPECT_EQ(tracker_.state().twist_counts, 3000);
}

TEST_F(LinkTest, RejectsCorruptedFramesAndCountsThem) {
  start();
  ASSERT_TRUE(streaming_frames(10));
  sim_->set_faults({0.0, 0.05, 11});
  sim_->step(-7000, 2500, 300);
  ASSERT_TRUE(streaming_frames(400));
  sim_->set_faults({});
  ASSERT_TRUE(streaming_frames(20));
  const LinkStats st = link_->stats();
  EXPECT_GT(st.crc_errors + st.cobs_errors, 0u);
  EXPECT_EQ(st.lost, missing_in(received_.back().epoch));
  // every corrupted frame is missing, plus at most one neighbour each (a hit delimiter)
  const auto truth = truth_.snapshot();
  std::uint64_t corrupted = 0;
  std::uint64_t overflow = 0;
  for (std::uint32_t q = received_.front().seq; q <= received_.back().seq; ++q) {
    if (truth.at(q).fate == FrameFate::kCorrupted) ++corrupted;
    if (truth.at(q).fate == FrameFate::kTxOverflow) ++overflow;
  }
  EXPECT_GE(st.lost, corrupted + overflow);
  EXPECT_LE(st.lost, 2 * corrupted + overflow);
  EXPECT_EQ(wrong_, 0);
  EXPECT_EQ(tracker_.state().insertion_counts, -7000);
  EXPECT_EQ(tracker_.state().twist_counts, 2500);
}

TEST_F(LinkTest, ReconnectsAfterUnplugAndHoldsTheState) {
  start();
  ASSERT_TRUE(streaming_frames(10));
  sim_->step(1000, 200, 10);
  ASSERT_TRUE(drain_until([&] { return tracker_.state().insertion_counts == 1000; }));
  const std::uint32_t epoch0 = received_.back().epoch;
  sim_->unplug(300, /*power_cycle=*/false);
  ASSERT_TRUE(wait_until([&] { return sim_->unplugged(); }));
  ASSERT_TRUE(wait_until([&] { return link_->state() != LinkState::kStreaming; }));
  // motion while unplugged is not seen: the state holds and does not jump at reconnect
  sim_->step(500, 500, 1);
  ASSERT_TRUE(drain_until([&] { return !received_.empty() && received_.back().epoch != epoch0; }, 8000))
      << link_->stats().last_error;
  EXPECT_EQ(tracker_.state().insertion_counts, 1000);
  EXPECT_EQ(tracker_.state().twist_counts, 200);
  sim_->step(300, -50, 10);
  ASSERT_TRUE(drain_until([&] { return tracker_.state().insertion_counts == 1300; }));
  EXPECT_EQ(tracker_.state().twist_counts, 150);
  const LinkStats st = link_->stats();
  EXPECT_GE(st.disconnects, 1u);
  EXPECT_EQ(st.connects, 2u);
  EXPECT_EQ(tracker_.rezeros(), 1u);
  EXPECT_EQ(tracker_.discontinuities(), 0u);
  EXPECT_EQ(wrong_, 0);
}

TEST_F(LinkTest, ReconnectsAfterAPowerCycleWithoutAJump) {
  start();
  ASSERT_TRUE(streaming_frames(10));
  sim_->step(40000, -9000, 20);
  ASSERT_TRUE(drain_until([&] { return tracker_.state().insertion_counts == 40000; }));
  sim_->unplug(200, /*power_cycle=*/true);
  ASSERT_TRUE(wait_until([&] { return sim_->unplugged(); }));
  ASSERT_TRUE(drain_until([&] { return link_->stats().connects == 2 && !received_.empty() && received_.back().seq > 5 &&
                                       received_.back().epoch > received_.front().epoch; }, 8000));
  // the device restarted from zero counts; the host continues from the held state
  EXPECT_EQ(tracker_.state().insertion_counts, 40000);
  EXPECT_EQ(tracker_.state().twist_counts, -9000);
  sim_->step(-100, 100, 5);
  ASSERT_TRUE(drain_until([&] { return tracker_.state().insertion_counts == 39900; }));
  EXPECT_EQ(tracker_.state().twist_counts, -8900);
}

TEST_F(LinkTest, DetectsAStallAndRecovers) {
  LinkConfig lc;
  lc.stall_timeout_ms = 150;  // well above scheduling hiccups on a loaded CI machine
  lc.stall_reconnect_ms = 5000;
  start({}, lc);
  ASSERT_TRUE(streaming_frames(10));
  sim_->stall(600);
  ASSERT_TRUE(wait_until([&] { return link_->state() == LinkState::kStalled; }));
  sim_->step(800, 0, 1);  // the device keeps counting during the stall
  ASSERT_TRUE(drain_until([&] { return link_->state() == LinkState::kStreaming && tracker_.state().insertion_counts == 800; }));
  const LinkStats st = link_->stats();
  EXPECT_GE(st.stalls, 1u);
  EXPECT_EQ(st.disconnects, 0u);
  EXPECT_EQ(st.gaps, 1u);  // the stalled frames form one gap
  EXPECT_EQ(st.lost, missing_in(received_.back().epoch));
  EXPECT_GT(st.lost, 0u);
  EXPECT_EQ(wrong_, 0);
}

TEST_F(LinkTest, ReopensThePortAfterALongStall) {
  LinkConfig lc;
  lc.stall_timeout_ms = 50;
  lc.stall_reconnect_ms = 200;
  start({}, lc);
  ASSERT_TRUE(streaming_frames(10));
  sim_->stall(600);
  ASSERT_TRUE(drain_until([&] { return link_->stats().connects >= 2 && link_->state() == LinkState::kStreaming; }, 8000));
  ASSERT_TRUE(streaming_frames(10));
  const LinkStats st = link_->stats();
  EXPECT_GE(st.stalls, 1u);
  EXPECT_GE(st.disconnects, 1u);
  EXPECT_EQ(wrong_, 0);
}

TEST_F(LinkTest, ASlowRateIsNotAStall) {
  LinkConfig lc;
  lc.rate_hz = 100;  // the firmware's slowest rate: 10 ms between frames, twice the stall timeout
  lc.stall_timeout_ms = 5;
  start({}, lc);
  ASSERT_TRUE(streaming_frames(8));
  const LinkStats st = link_->stats();
  EXPECT_EQ(received_.back().sample_period_us, 10000u);
  EXPECT_EQ(st.stalls, 0u);
  EXPECT_EQ(st.lost, 0u);
}

TEST_F(LinkTest, SurvivesGarbageFromTheRig) {
  start();
  ASSERT_TRUE(streaming_frames(10));
  for (int k = 0; k < 5; ++k) {
    sim_->garbage(3000);
    sim_->step(1000, -1000, 20);
    ASSERT_TRUE(streaming_frames(30));
  }
  ASSERT_TRUE(drain_until([&] { return tracker_.state().insertion_counts == 5000; }));
  EXPECT_EQ(tracker_.state().twist_counts, -5000);
  const LinkStats st = link_->stats();
  EXPECT_GT(st.errors(), 0u);
  EXPECT_EQ(st.connects, 1u);
  EXPECT_EQ(wrong_, 0);
}

TEST_F(LinkTest, FollowsADeviceResetWhileConnected) {
  start();
  ASSERT_TRUE(streaming_frames(10));
  sim_->step(2500, 0, 5);
  ASSERT_TRUE(drain_until([&] { return tracker_.state().insertion_counts == 2500; }));
  sim_->reset_device();  // counters and seq restart; DeviceInfo says it is not streaming
  ASSERT_TRUE(drain_until([&] { return link_->stats().restarts == 1; }));
  ASSERT_TRUE(streaming_frames(10));
  EXPECT_EQ(tracker_.state().insertion_counts, 2500);
  sim_->step(10, 0, 1);
  ASSERT_TRUE(drain_until([&] { return tracker_.state().insertion_counts == 2510; }));
}

// the simulated rig as the qemu bench board: the firmware's bench source follows bench_motion,
// moves only while streaming, and frame n of the trajectory shows it after n + 1 ticks
TEST_F(LinkTest, ABenchBoardFollowsBenchMotionExactly) {
  SimRigConfig sc;
  sc.device.bench_encoder = true;
  start(sc);
  ASSERT_TRUE(streaming_frames(5));
  const std::size_t before = received_.size();
  sim_->step(999, 999, 1);  // a bench board's encoders ignore the motion source and steps
  link_->bench_motion(1000, -400, 10, cathlab_rig_InputBit_INPUT_PEDAL_FLUORO);
  link_->bench_motion(-3, 0, 0, 0);
  ASSERT_TRUE(drain_until([&] { return received_.size() > before + 40; }));
  // the first frame that moved starts the trajectory: 100 / -40 per tick, then -3 on one tick
  std::size_t m = before;
  while (m < received_.size() && received_[m].insertion.raw == 0) ++m;
  ASSERT_LT(m + 30, received_.size());
  for (std::size_t j = 0; j < 30; ++j) {
    const RigSample& s = received_[m + j];
    const std::int32_t k = static_cast<std::int32_t>(std::min<std::size_t>(j + 1, 10));
    EXPECT_EQ(s.insertion.raw, 100 * k - (j >= 10 ? 3 : 0)) << j;
    EXPECT_EQ(s.twist.raw, -40 * k) << j;
  }
  // the pedal shows after the firmware's 5 ms debounce, i.e. not on the segment's first tick
  EXPECT_EQ(received_[m].inputs & cathlab_rig_InputBit_INPUT_PEDAL_FLUORO, 0u);
  EXPECT_NE(received_[m + 5].inputs & cathlab_rig_InputBit_INPUT_PEDAL_FLUORO, 0u);
  EXPECT_EQ(link_->stats().lost, 0u);
  EXPECT_EQ(wrong_, 0);
}

TEST_F(LinkTest, HostSideStopAndRestart) {
  start();
  ASSERT_TRUE(streaming_frames(10));
  link_->stop();
  EXPECT_EQ(link_->state(), LinkState::kStopped);
  drain();
  link_->start();
  ASSERT_TRUE(streaming_frames(10));
  EXPECT_EQ(link_->stats().connects, 2u);
  // joining a device that kept streaming cuts a frame: that is not a link error
  EXPECT_EQ(link_->stats().errors(), 0u);
  EXPECT_EQ(link_->stats().handshake_failures, 0u);
  EXPECT_EQ(wrong_, 0);
}

TEST(LinkNoDevice, CountsHandshakeFailuresOnASilentPort) {
  Pty silent;  // a pty nobody answers on
  LinkConfig lc;
  lc.handshake_timeout_ms = 20;
  lc.handshake_attempts = 2;
  const std::string path = silent.slave_path();
  lc.open = [path] { return std::make_unique<PosixPort>(path); };
  Link link(lc);
  link.start();
  ASSERT_TRUE(wait_until([&] { return link.stats().handshake_failures >= 2; }));
  link.stop();
  const LinkStats st = link.stats();
  EXPECT_NE(st.last_error.find("no DeviceInfo"), std::string::npos) << st.last_error;
  EXPECT_EQ(st.connects, 0u);
}

TEST(LinkNoDevice, CountsOpenFailures) {
  LinkConfig lc;
  lc.reconnect_interval_ms = 5;
  lc.open = []() -> std::unique_ptr<BytePort> { throw PortError("/dev/ttyNOPE: No such file or directory"); };
  Link link(lc);
  link.start();
  ASSERT_TRUE(wait_until([&] { return link.stats().open_failures >= 3; }));
  EXPECT_EQ(link.state(), LinkState::kDown);
  link.stop();
  EXPECT_NE(link.stats().last_error.find("ttyNOPE"), std::string::npos);
}

TEST(LinkConfigCheck, NamesTheBadField) {
  LinkConfig lc;
  try {
    Link l(lc);
    FAIL() << "no opener accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("LinkConfig.open"), std::string::npos);
  }
  lc.open = [] { return std::unique_ptr<BytePort>(); };
  lc.stall_timeout_ms = 0;
  EXPECT_THROW(Link l(lc), std::invalid_argument);
}

}  // namespace
}  // namespace cathlab::rig

namespace cathlab::rig {
namespace {

TEST_F(LinkTest, ScriptDrivenRigArrivesWhereTheScriptEnds) {
  start();
  ASSERT_TRUE(streaming_frames(5));
  // 0.2 s at 50 mm/s then 0.1 s at -20 mm/s and 180 deg/s, through the nominal scales
  const Calibration nominal = nominal_calibration(4096, 4096);
  auto script = std::make_shared<ScriptMotion>(parse_motion_script("0.2 50 0\n0.1 -20 180\n"), nominal.insertion.scale,
                                               nominal.twist.scale);
  sim_->set_motion(script);
  const std::int64_t ins = std::llround((50 * 0.2 - 20 * 0.1) / nominal.insertion.scale);
  const std::int64_t tw = std::llround((180 * 0.1) * std::numbers::pi / 180.0 / nominal.twist.scale);
  ASSERT_TRUE(drain_until([&] { return tracker_.state().insertion_counts == ins && tracker_.state().twist_counts == tw; }))
      << tracker_.state().insertion_counts << " " << tracker_.state().twist_counts;
  EXPECT_NEAR(tracker_.state().insertion.value, 8.0, nominal.insertion.scale);
  EXPECT_EQ(wrong_, 0);
}

}  // namespace
}  // namespace cathlab::rig

#include "cathlab/rig/rig_input.hpp"

namespace cathlab::rig {
namespace {

TEST(RigInput, UsesAFileOfAnotherBoxOnlyWhenForcedAndSaysSo) {
  SimRig sim;
  sim.start();
  LinkConfig lc;
  lc.open = test::sim_opener(sim);
  Calibration cal = nominal_calibration(4096, 4096);
  cal.source = CalibrationSource::kFile;
  cal.origin = "cal.json";
  cal.insertion.scale = 0.01;
  cal.insertion.direction = -1;
  cal.device_uid = 0x12345678;  // not the simulated box
  for (const bool force : {false, true}) {
    cal.force = force;
    RigInput in(lc, cal);
    in.start();
    ASSERT_TRUE(wait_until([&] { return in.update().valid && in.link_up(); }));
    const std::int64_t at = in.state().insertion_counts;
    sim.step(1000, 0, 10);
    ASSERT_TRUE(wait_until([&] { return in.update().insertion_counts == at + 1000; }));
    const double mm = in.state().insertion.value - (force ? -0.01 : std::numbers::pi * 20.0 / 4096.0) * static_cast<double>(at);
    // refused: the box's own nominal scale; forced: the file's
    EXPECT_NEAR(mm, force ? -10.0 : 1000 * std::numbers::pi * 20.0 / 4096.0, 1e-9) << force;
    EXPECT_NE(in.calibration_warning().find("12345678"), std::string::npos) << in.calibration_warning();
    EXPECT_NE(in.calibration_warning().find("5100cafe"), std::string::npos) << in.calibration_warning();
    EXPECT_NE(in.calibration_warning().find(force ? "used anyway" : "not used"), std::string::npos)
        << in.calibration_warning();
    in.stop();
  }
  sim.stop();
}

TEST(RigInput, WithoutAFileShowsTheMillimetresOfTheConnectedBoxsDeviceInfo) {
  // a box like the qemu target: 2000 counts per rev on a 20 mm wheel
  SimRigConfig sc;
  sc.device.insertion_counts_per_rev = 2000;
  SimRig sim(sc);
  sim.start();
  LinkConfig lc;
  lc.open = test::sim_opener(sim);
  RigInput in(lc, nominal_until_connected());
  in.start();
  ASSERT_TRUE(wait_until([&] { return in.update().valid && in.link_up(); }));
  sim.step(1996, 0, 10);
  ASSERT_TRUE(wait_until([&] { return in.update().insertion_counts == 1996; }));
  EXPECT_NEAR(in.state().insertion.value, 62.706, 5e-4);
  const std::string src = in.calibration_source();
  EXPECT_NE(src.find("nominal from DeviceInfo of cathlab-sim uid 5100cafe: 0.031416 mm/count"), std::string::npos)
      << src;
  EXPECT_EQ(in.calibration_warning(), "");
  in.stop();
  sim.stop();
}

}  // namespace
}  // namespace cathlab::rig

#include <unistd.h>

#include "cathlab/rig/recording.hpp"

namespace cathlab::rig {
namespace {

TEST_F(LinkTest, RecordingReplaysToTheLiveTrajectoryBitForBit) {
  SimRigConfig sc;
  sc.faults = {0.01, 0.01, 5};  // with gaps and CRC errors in the recorded stream
  start(sc);
  sim_->set_motion(std::make_shared<DemoMotion>(3000.0, 0.5, 900.0));
  char dir[] = "/tmp/cathlab-rec-link-XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  const std::string path = std::string(dir) + "/rec.txt";
  std::vector<ReplayPoint> live;
  {
    RecordingWriter w(path);
    RigTracker t;
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(600)) {
      RigSample s;
      while (link_->pop(s)) {
        if (w.count() == 0) w.device(link_->stats().info);
        w.write(s);
        t.apply(s);
        live.push_back({t.state().seq, t.state().t_us, t.state().insertion.value, t.state().twist.value,
                        t.state().inputs});
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  ASSERT_GT(live.size(), 100u) << link_state_name(link_->state()) << " " << link_->stats().last_error << " frames " << link_->stats().frames << " overflow " << link_->stats().queue_overflows;
  const Recording rec = read_recording(path);
  ASSERT_EQ(rec.devices.size(), 1u);
  EXPECT_TRUE(check_recording(rec).empty());
  const auto replayed = replay(rec.samples, recording_nominal(rec));
  ASSERT_EQ(replayed.size(), live.size());
  EXPECT_EQ(trajectory_hash(replayed), trajectory_hash(live));
  EXPECT_GT(link_->stats().lost, 0u);
  ::unlink(path.c_str());
  ::rmdir(dir);
}

}  // namespace
}  // namespace cathlab::rig

namespace cathlab::rig {
namespace {

TEST_F(LinkTest, ARecordingPlayedIntoTheSimulatedRigComesBackTheSame) {
  // a recorded pass: 400 ms of a push and a twist with a turn-around, 1 kHz, then still
  std::vector<RigSample> rec;
  Counts ins(123456);
  Counts tw(-777);
  for (std::uint32_t k = 0; k < 400; ++k) {
    RigSample s;
    s.seq = k;
    s.t_us = 5000000 + 1000 * std::uint64_t{k};
    s.epoch = 1;
    ins = count_add(ins, k < 250 ? 7 : -3);
    tw = count_add(tw, static_cast<std::int32_t>(k % 5));
    s.insertion = ins;
    s.twist = tw;
    rec.push_back(s);
  }
  const auto want = replay(rec, nominal_calibration(4096, 4096));
  start();
  sim_->set_motion(std::make_shared<RecordedMotion>(rec));  // starts with the stream already running
  const std::int64_t want_ins = 249 * 7 - 150 * 3;          // first sample is the reference
  ASSERT_TRUE(drain_until([&] {
    return tracker_.state().insertion_counts == want_ins && received_.size() > 500;
  })) << tracker_.state().insertion_counts;
  // the live state ends exactly where replaying the file ends, and passed the same extremes
  EXPECT_EQ(tracker_.state().insertion.value, want.back().insertion_mm);
  EXPECT_EQ(tracker_.state().twist.value, want.back().twist_rad);
  EXPECT_EQ(hi_, 249 * 7);
  EXPECT_EQ(lo_, 0);
  EXPECT_EQ(wrong_, 0);
}

}  // namespace
}  // namespace cathlab::rig

namespace cathlab::rig {
namespace {

TEST_F(LinkTest, RecordWritesExactlyTheFramesAskedForWithTheDeviceLine) {
  start();
  ASSERT_TRUE(wait_until([&] { return link_->stats().frames >= 200; }));  // more queued than asked for
  char dir[] = "/tmp/cathlab-rec-n-XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  const std::string path = std::string(dir) + "/rec.txt";
  {
    RecordingWriter w(path);
    RecordLimits lim;
    lim.frames = 50;
    lim.duration_s = 10.0;
    record(*link_, w, lim);
    EXPECT_EQ(w.count(), 50u);
  }
  const Recording rec = read_recording(path);
  EXPECT_EQ(rec.samples.size(), 50u);
  ASSERT_EQ(rec.devices.size(), 1u);
  EXPECT_STREQ(rec.devices[0].board_id, "cathlab-sim");
  EXPECT_TRUE(check_recording(rec).empty());
  ::unlink(path.c_str());
  ::rmdir(dir);
}

TEST(Record, WithNoRigSaysWhyItGotNothing) {
  LinkConfig lc;
  lc.open = port_opener({"/tmp/cathlab-no-such-rig", PortKind::kPosix});
  Link link(lc);
  link.start();
  char dir[] = "/tmp/cathlab-rec-none-XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  const std::string path = std::string(dir) + "/rec.txt";
  RecordingWriter w(path);
  RecordLimits lim;
  lim.duration_s = 0.3;
  record(link, w, lim);
  const std::string why = why_no_samples(link.stats());
  link.stop();
  EXPECT_EQ(w.count(), 0u);
  EXPECT_TRUE(why.find("the link was down") != std::string::npos ||
              why.find("the link was connecting") != std::string::npos)
      << why;
  EXPECT_NE(why.find("failed opens"), std::string::npos) << why;
  EXPECT_NE(why.find("0 frames"), std::string::npos) << why;
  EXPECT_NE(why.find("/tmp/cathlab-no-such-rig"), std::string::npos) << why;
  ::unlink(path.c_str());
  ::rmdir(dir);
}

}  // namespace
}  // namespace cathlab::rig
