// rig_emulate_test — `cathlab rig emulate` as a bench tester runs it: the program (with its
// default image next to it in the build tree) starts the emulated box, prints its port, and a
// host at its default settings reads a correct stream from the printed port (rig::Link over
// open_port with a default PortSpec, as `cathlab rig monitor --port` does). SIGTERM stops the
// emulator: it exits 0, removes its --link symlink, and qemu is gone (the pty hangs up).
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "bench_info.h"
#include "cathlab/rig/link.hpp"
#include "cathlab/rig/port.hpp"
#include "cathlab_fw/child_process.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kHangGuardMs = 60000;  // hang guard only; nothing here is timed

std::string temp_link() {
  return (testing::TempDir().empty() ? std::string("/tmp/") : testing::TempDir()) + "cathlab-emulate-" +
         std::to_string(::getpid()) + ".pty";
}

// reads frames through the host's link until `count` arrived; every frame checked in order
std::vector<cathlab::rig::RigSample> read_frames(const std::string& port, std::size_t count,
                                                 cathlab::rig::LinkStats& stats) {
  cathlab::rig::PortSpec spec;  // host defaults: 3 Mbaud 8N1, the port kind picked by open_port
  spec.path = port;
  cathlab::rig::LinkConfig lc;
  lc.open = cathlab::rig::port_opener(spec);
  lc.rate_hz = 0;  // keep the box's rate (set by --rate)
  lc.handshake_attempts = 50;
  lc.stall_reconnect_ms = 600000;
  cathlab::rig::Link link(lc);
  link.start();
  std::vector<cathlab::rig::RigSample> frames;
  auto last = Clock::now();
  while (frames.size() < count && Clock::now() - last < std::chrono::milliseconds(kHangGuardMs)) {
    cathlab::rig::RigSample s;
    while (frames.size() < count && link.pop(s)) {
      frames.push_back(s);
      last = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  link.stop();
  stats = link.stats();
  return frames;
}

TEST(RigEmulate, HostReadsTheEmulatedBoxFromThePrintedPort) {
  const std::string link = temp_link();
  cathlab::fw::ChildProcess emu;
  std::string err;
  ASSERT_TRUE(emu.start({CATHLAB_PROGRAM, "rig", "emulate", "--qemu", QEMU_SYSTEM_ARM, "--link", link, "--rate", "500"},
                        err))
      << err;
  // "connect with: cathlab rig monitor --port PATH\n"
  std::string port, seen;
  ASSERT_TRUE(emu.read_until("cathlab rig monitor --port ", '\n', kHangGuardMs, port, seen)) << seen;
  EXPECT_EQ(port, link);
  EXPECT_NE(seen.find("on /dev/pts/"), std::string::npos) << seen;
  EXPECT_NE(seen.find("qemu_netduino2.elf"), std::string::npos) << "default image not used: " << seen;
  ASSERT_EQ(emu.exited(), -1) << seen;

  cathlab::rig::LinkStats st;
  const auto frames = read_frames(port, 600, st);
  ASSERT_EQ(frames.size(), 600u) << st.last_error;
  EXPECT_STREQ(st.info.board_id, bench_info::kBoardId);
  EXPECT_EQ(st.info.insertion_counts_per_rev, bench_info::kInsertionCountsPerRev);
  EXPECT_EQ(st.lost, 0u);
  EXPECT_EQ(st.errors(), 0u);
  // --rate 500 took effect before this host connected; device time advances one period per frame
  std::size_t bad = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    if (f.sample_period_us != 2000u && bad++ < 5) ADD_FAILURE() << "frame " << i << " period " << f.sample_period_us;
    if (i == 0) continue;
    if (f.seq != frames[i - 1].seq + 1 && bad++ < 5) ADD_FAILURE() << "frame " << i << " seq " << f.seq;
    const auto dt = static_cast<std::int64_t>(f.t_us - frames[i - 1].t_us);
    if (std::llabs(dt - 2000) > 10 && bad++ < 5) ADD_FAILURE() << "frame " << i << " dt " << dt << " us";
    // the box stands still: nothing moves it but bench_motion
    if ((f.insertion.raw != 0 || f.twist.raw != 0) && bad++ < 5) ADD_FAILURE() << "frame " << i << " moved";
  }
  EXPECT_EQ(bad, 0u);

  // SIGTERM (as from Ctrl-C's SIGINT): qemu stops, the emulator exits 0 and cleans up
  cathlab::rig::PortSpec spec;
  spec.path = port;
  auto held = cathlab::rig::open_port(spec);
  emu.signal(SIGTERM);
  EXPECT_EQ(emu.wait_exit(kHangGuardMs), 0) << emu.take_output();
  EXPECT_NE(::access(link.c_str(), F_OK), 0) << "the --link symlink was left behind";
  std::uint8_t buf[256];
  cathlab::rig::IoStatus status = cathlab::rig::IoStatus::kOk;
  for (int i = 0; i < 1000 && status != cathlab::rig::IoStatus::kClosed && status != cathlab::rig::IoStatus::kError; ++i) {
    status = held->read(buf, sizeof buf, 10).status;  // drain what qemu sent before it ended
  }
  EXPECT_TRUE(status == cathlab::rig::IoStatus::kClosed || status == cathlab::rig::IoStatus::kError)
      << "the pty still answers: qemu was not stopped";
}

TEST(RigEmulate, MissingImageIsAClearError) {
  cathlab::fw::ChildProcess emu;
  std::string err;
  ASSERT_TRUE(emu.start({CATHLAB_PROGRAM, "rig", "emulate", "--qemu", QEMU_SYSTEM_ARM, "--image", "/nonexistent.elf"}, err))
      << err;
  EXPECT_EQ(emu.wait_exit(kHangGuardMs), 1);
  EXPECT_NE(emu.take_output().find("/nonexistent.elf"), std::string::npos);
}

}  // namespace
