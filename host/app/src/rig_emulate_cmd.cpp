// cathlab rig emulate — the bench box without hardware: the firmware's qemu image
// (build/firmware-mcu/qemu_netduino2.elf, the same App as the real box on qemu's netduino2) with
// its serial port on a pty, for pointing the host tools at (rig monitor / record / calibrate,
// cathlab run --port). Runs until Ctrl-C / SIGTERM (then stops qemu) or until qemu ends.
// The box moves only by HostCommand.bench_motion (it has no encoder inputs), so a connected
// host sees counts standing still unless it drives them (docs/firmware.md).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "cathlab/rig/link.hpp"
#include "cathlab/rig/port.hpp"
#include "cathlab/rig/pty.hpp"
#include "cathlab/rig/status_text.hpp"
#include "cathlab_fw/qemu_bench.hpp"
#include "cli.hpp"

namespace cathlab::app {
namespace {

constexpr const char* kCmd = "cathlab rig emulate";

std::atomic<bool> g_emulate_stop{false};
void on_emulate_signal(int) { g_emulate_stop.store(true); }

std::string program_path() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("cathlab");
}

wire::HostCommand command(pb_size_t tag) {
  wire::HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = tag;
  return c;
}

// one connection with the host's link: once the stream runs, set the rate (again every 0.5 s:
// commands written while qemu is still connecting the pty can be lost) until a frame ran at the
// new period, clear the status flags that boot-time bytes raised, stop the stream. The box keeps
// the rate for the next host (a host that asks for its own rate changes it again).
bool set_device_rate(const std::string& pty, std::uint32_t rate_hz, std::string& error) {
  rig::LinkConfig lc;
  lc.open = rig::port_opener(rig::PortSpec{pty, rig::PortKind::kPosix, rig::kDefaultBaud});
  lc.rate_hz = 0;
  lc.handshake_attempts = 50;  // qemu forwards the pty only once it notices the open
  rig::Link link(lc);
  link.start();
  const std::uint32_t period_us = (1000000u + rate_hz / 2u) / rate_hz;
  wire::HostCommand set_rate = command(cathlab_rig_HostCommand_set_rate_tag);
  set_rate.body.set_rate.rate_hz = rate_hz;
  bool at_rate = false;
  rig::RigSample s;
  auto next_send = std::chrono::steady_clock::now();
  const auto deadline = next_send + std::chrono::seconds(20);
  while (!at_rate && std::chrono::steady_clock::now() < deadline && !g_emulate_stop.load()) {
    while (!at_rate && link.pop(s)) at_rate = s.sample_period_us == period_us;
    if (!at_rate && link.stats().frames > 0 && std::chrono::steady_clock::now() >= next_send) {
      link.send(set_rate);
      next_send = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (at_rate) link.send(command(cathlab_rig_HostCommand_clear_status_tag));
  link.stop();
  if (!at_rate) {
    const rig::LinkStats st = link.stats();
    error = st.frames == 0 ? "no stream from the emulated box: " + st.last_error
                           : "no frame at " + std::to_string(period_us) + " us from the emulated box (" +
                                 std::to_string(st.frames) + " frames, the last at " +
                                 std::to_string(s.sample_period_us) + " us with status " +
                                 rig::describe_status(s.status) + "; " + st.last_error + ")";
    return false;
  }
  return true;
}

}  // namespace

int rig_emulate_main(int argc, char** argv) {
  fw::QemuBenchConfig cfg;
  cfg.image = fw::qemu_bench_image_beside(program_path());
  std::string link_path;
  double rate_hz = 0.0;
  double duration_s = 0.0;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--image") cfg.image = cli_value(kCmd, argc, argv, i);
    else if (a == "--qemu") cfg.qemu = cli_value(kCmd, argc, argv, i);
    else if (a == "--link") link_path = cli_value(kCmd, argc, argv, i);
    else if (a == "--rate") rate_hz = cli_number(kCmd, a, cli_value(kCmd, argc, argv, i));
    else if (a == "--duration") duration_s = cli_number(kCmd, a, cli_value(kCmd, argc, argv, i));
    else throw std::invalid_argument(std::string(kCmd) + ": unknown option " + a);
  }
  if (char* full = ::realpath(cfg.image.c_str(), nullptr)) {
    cfg.image = full;
    std::free(full);
  }
  if (rate_hz < 0.0 || duration_s < 0.0) throw std::invalid_argument(std::string(kCmd) + ": --rate and --duration must not be negative");

  g_emulate_stop.store(false);
  std::signal(SIGINT, on_emulate_signal);
  std::signal(SIGTERM, on_emulate_signal);
  fw::QemuBench qemu;
  std::string error;
  if (!qemu.start(cfg, error)) {
    std::fprintf(stderr, "%s: %s\n", kCmd, error.c_str());
    return 1;
  }
  if (rate_hz > 0.0 && !set_device_rate(qemu.pty_path(), static_cast<std::uint32_t>(rate_hz), error)) {
    std::fprintf(stderr, "%s: --rate: %s\n", kCmd, error.c_str());
    return 1;
  }
  if (!link_path.empty()) rig::update_symlink(link_path, qemu.pty_path());
  const std::string port = link_path.empty() ? qemu.pty_path() : link_path;
  std::printf("emulated box (qemu netduino2, %s) on %s%s%s\n", cfg.image.c_str(), qemu.pty_path().c_str(),
              link_path.empty() ? "" : ", linked from ", link_path.c_str());
  if (rate_hz > 0.0) std::printf("sample rate set to %.0f Hz\n", rate_hz);
  std::printf("connect with: cathlab rig monitor --port %s\n", port.c_str());
  std::printf("(Ctrl-C stops the emulator)\n");
  std::fflush(stdout);

  const auto t0 = std::chrono::steady_clock::now();
  int status = -1;
  while (!g_emulate_stop.load()) {
    if ((status = qemu.exited()) >= 0) break;
    const std::string out = qemu.take_output();
    if (!out.empty()) std::fprintf(stderr, "qemu: %s", out.c_str());
    if (duration_s > 0.0 && std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(duration_s)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  qemu.stop();
  if (!link_path.empty()) ::unlink(link_path.c_str());
  if (status >= 0) {
    std::fprintf(stderr, "%s: qemu ended with status %d%s\n", kCmd, status, status == 1 ? " (firmware fault)" : "");
    return 1;
  }
  std::printf("emulator stopped\n");
  return 0;
}

}  // namespace cathlab::app
