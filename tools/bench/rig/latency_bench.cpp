// latency of the rig link: from a frame being put on the port (write() into the pty master
// called) to the sample being available to the consumer (Link::pop succeeds), and the
// two parts: port → the reader's read() returned (kernel + reader wake-up), and read → pop
// (decode, queue, and the consumer getting the CPU). Median and p99 as counters.
// The pty write is inside the first figure (pty_write_median_us shows its cost): on a pty the
// kernel may deliver to the reader before write() returns, so its return is no start mark.
//
//   build/bench/bench_rig --benchmark_counters_tabular=true
//
// BM_LinkLatency/paced:1 sends at 1 kHz (the reader sleeps in poll between frames, as with
// the real rig); paced:0 sends the next frame as soon as the previous one was consumed.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "cathlab/rig/link.hpp"
#include "cathlab/rig/pty.hpp"
#include "cathlab/rig/sim_rig.hpp"
#include "cathlab/stats/percentiles.hpp"

namespace {

using namespace cathlab;
using namespace cathlab::rig;

// answers the handshake on the master side until the host starts the stream
void serve_handshake(const Pty& pty) {
  SimFirmware dev;  // the firmware answers (its boot output first)
  std::vector<std::uint8_t> out = dev.feed(nullptr, 0, 0);
  std::uint8_t rx[256];
  while (!dev.streaming()) {
    const ssize_t r = ::read(pty.master_fd(), rx, sizeof rx);
    if (r > 0) {
      const auto reply = dev.feed(rx, static_cast<std::size_t>(r), 0);
      out.insert(out.end(), reply.begin(), reply.end());
    }
    if (!out.empty()) {
      if (::write(pty.master_fd(), out.data(), out.size()) > 0) out.clear();
    }
    if (r <= 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

double percentile(const std::vector<double>& v, double p) { return cathlab::stats::quantile(v, p); }

void BM_LinkLatency(benchmark::State& state) {
  const bool paced = state.range(0) != 0;
  Pty pty;
  LinkConfig lc = flood_link_config(pty.slave_path());
  lc.realtime_priority = 10;  // taken if this user has rtprio rights; the counter says
  Link link(lc);
  std::thread hs([&] { serve_handshake(pty); });
  link.start();
  hs.join();
  while (link.state() != LinkState::kStreaming) std::this_thread::sleep_for(std::chrono::milliseconds(1));

  std::vector<double> total_us;
  std::vector<double> host_us;
  std::vector<double> write_us;
  std::vector<double> read_us;
  std::uint32_t seq = 0;
  std::uint8_t buf[wire::kMaxDeviceFrameBytes];
  auto next = std::chrono::steady_clock::now();
  for (auto _ : state) {
    if (paced) {
      next += std::chrono::milliseconds(1);
      std::this_thread::sleep_until(next);
    }
    wire::DeviceMessage m = cathlab_rig_DeviceMessage_init_zero;
    m.which_body = cathlab_rig_DeviceMessage_frame_tag;
    m.body.frame.seq = seq++;
    m.body.frame.insertion_counts = static_cast<std::int32_t>(seq * 3);
    m.body.frame.sample_period_us = 1000;
    const std::size_t n = wire::encode_device_message(m, buf, sizeof buf);
    const auto t_write = Link::now_ns();
    if (::write(pty.master_fd(), buf, n) != static_cast<ssize_t>(n)) {
      state.SkipWithError("short write to the pty");
      break;
    }
    const auto t_written = Link::now_ns();
    RigSample s;
    while (!link.pop(s)) std::this_thread::yield();  // yield: on 2 loaded cores the reader needs one
    const auto t_pop = Link::now_ns();
    if (s.seq != seq - 1) {
      state.SkipWithError("popped a sample other than the one just written");
      break;
    }
    // from write() being called: on a pty the reader can finish before write() returns
    write_us.push_back(static_cast<double>(t_written - t_write) * 1e-3);
    total_us.push_back(static_cast<double>(t_pop - t_write) * 1e-3);
    host_us.push_back(static_cast<double>(t_pop - s.arrival_ns) * 1e-3);
    read_us.push_back(static_cast<double>(s.arrival_ns - t_write) * 1e-3);
    benchmark::DoNotOptimize(s);
  }
  link.stop();
  if (!total_us.empty()) {
    state.counters["port_to_consumer_median_us"] = percentile(total_us, 0.5);
    state.counters["port_to_consumer_p99_us"] = percentile(total_us, 0.99);
    state.counters["read_to_consumer_median_us"] = percentile(host_us, 0.5);
    state.counters["read_to_consumer_p99_us"] = percentile(host_us, 0.99);
    state.counters["pty_write_median_us"] = percentile(write_us, 0.5);
    state.counters["port_to_read_median_us"] = percentile(read_us, 0.5);
    state.counters["port_to_read_p99_us"] = percentile(read_us, 0.99);
    state.counters["reader_sched_fifo"] = link.stats().realtime ? 1 : 0;
  }
}
BENCHMARK(BM_LinkLatency)->ArgName("paced")->Arg(1)->Arg(0)->Iterations(3000)->Unit(benchmark::kMicrosecond);

}  // namespace
