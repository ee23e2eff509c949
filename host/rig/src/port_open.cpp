// open_port: the policy that picks a port implementation for a spec.
#include <string>

#include "cathlab/rig/port.hpp"

namespace cathlab::rig {

bool serial_port_known(const std::string& name);  // port_serial.cpp

std::unique_ptr<BytePort> open_port(const PortSpec& spec) {
  std::string path = spec.path;
  if (path.empty()) {
    const auto rigs = find_rig_ports();
    if (rigs.empty()) {
      throw PortError("no rig found: no serial port with a CP2102N (10c4:ea60) or FT231X (0403:6015) bridge; "
                      "plug the box in or pass --port");
    }
    if (rigs.size() > 1) {
      std::string names;
      for (const auto& r : rigs) names += " " + r.name;
      throw PortError("several rig bridges found (" + names.substr(1) + "): pick one with --port");
    }
    path = rigs.front().name;
  }
  switch (spec.kind) {
    case PortKind::kSerial: return std::make_unique<SerialPort>(path, spec.baud);
    case PortKind::kPosix: return std::make_unique<PosixPort>(path, spec.baud);
    case PortKind::kAuto: break;
  }
  // libserialport only knows ports with a /sys/class/tty entry; ptys and symlinks go to termios
  if (serial_port_known(path)) {
    try {
      return std::make_unique<SerialPort>(path, spec.baud);
    } catch (const PortError&) {
      // e.g. a virtual tty without modem lines (TIOCMGET fails): termios can still drive it
    }
  }
  return std::make_unique<PosixPort>(path, spec.baud);
}

}  // namespace cathlab::rig
