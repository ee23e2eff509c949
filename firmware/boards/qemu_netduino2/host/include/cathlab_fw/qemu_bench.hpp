// qemu_bench — the bench box as a host process: qemu-system-arm running the netduino2 image,
// its USART1 on a pty. Used by `cathlab rig emulate` (a bench tester points the host tools at
// the pty) and by the qemu bench test, so both run the emulated box the same way.
//
// qemu runs with -icount shift=3,sleep=off: virtual time comes from the instruction count
// (8 ns per instruction), so the device's sample instants and t_us are deterministic and no
// tick is ever lost to host load; only the wall-clock rate of frames depends on the machine.
// The main loop of the bench image polls (no WFI), see boards/qemu_netduino2/board.cpp. Faults
// end qemu through semihosting with exit code 1. qemu runs as a ChildProcess (own process group:
// a Ctrl-C on the terminal reaches the caller, which stops qemu).
#pragma once

#include <string>
#include <vector>

#include "cathlab_fw/child_process.hpp"

namespace cathlab::fw {

struct QemuBenchConfig {
  std::string qemu{"qemu-system-arm"};  // program; a name without '/' is looked up on PATH
  std::string image;                    // qemu_netduino2.elf
  int pty_report_timeout_ms{30000};     // how long qemu may take to report its pty
};

// qemu's command line for the config (argv[0] included)
std::vector<std::string> qemu_bench_args(const QemuBenchConfig& config);

// where the build puts the bench image relative to a program in build/bin (build/firmware-mcu/)
std::string qemu_bench_image_beside(const std::string& program_path);

class QemuBench {
 public:
  // spawns qemu and waits until it reports the pty of its serial port; false with `error` set
  bool start(const QemuBenchConfig& config, std::string& error);
  const std::string& pty_path() const { return pty_; }
  // qemu's exit status once it has ended (1: firmware fault), -1 while it runs
  int exited() { return qemu_.exited(); }
  // what qemu wrote to stdout/stderr since the last call (warnings; never blocks)
  std::string take_output() { return qemu_.take_output(); }
  // SIGTERM and wait; idempotent (also on destruction)
  void stop() { qemu_.stop(); }

 private:
  ChildProcess qemu_;
  std::string pty_;
};

}  // namespace cathlab::fw
