// qemu_bench: qemu with the bench image, and the pty it made.
#include "cathlab_fw/qemu_bench.hpp"

#include <unistd.h>

namespace cathlab::fw {

std::vector<std::string> qemu_bench_args(const QemuBenchConfig& c) {
  return {c.qemu, "-M", "netduino2", "-nographic", "-monitor", "none",
          "-chardev", "pty,id=rig", "-serial", "chardev:rig",
          "-icount", "shift=3,sleep=off",
          "-semihosting-config", "enable=on,target=native",
          "-no-reboot", "-kernel", c.image};
}

std::string qemu_bench_image_beside(const std::string& program_path) {
  const auto slash = program_path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : program_path.substr(0, slash);
  return dir + "/../firmware-mcu/qemu_netduino2.elf";
}

bool QemuBench::start(const QemuBenchConfig& config, std::string& error) {
  stop();
  if (::access(config.image.c_str(), R_OK) != 0) {
    error = "bench image " + config.image + " not readable (build the target cathlab_firmware, or pass the image)";
    return false;
  }
  if (!qemu_.start(qemu_bench_args(config), error)) return false;
  // "char device redirected to /dev/pts/N (label rig)"
  std::string seen;
  if (qemu_.read_until("redirected to ", ' ', config.pty_report_timeout_ms, pty_, seen)) {
    std::string rest;
    qemu_.read_until("", '\n', config.pty_report_timeout_ms, rest, seen);  // " (label rig)"
    return true;
  }
  error = "qemu did not report its pty; output: " + seen;
  stop();
  return false;
}

}  // namespace cathlab::fw
