// port — the byte stream under the rig link, behind one small interface.
//
// Two implementations:
//  - SerialPort: libserialport, for the USB-UART bridge on the real box (CP2102N 10c4:ea60,
//    FT231X 0403:6015). Lists ports and picks the rig by USB VID/PID.
//  - PosixPort: a termios file descriptor, for ptys (the simulated rig, qemu) and any tty.
//    libserialport 0.1.1 cannot open a pty (sp_get_port_by_name wants /sys/class/tty, sp_open
//    fails TIOCMGET with ENOTTY), so tests on ptys go through this one — and everything above
//    the port (decoding, stall and unplug detection, reconnect) is the same code for both.
//
// A port is opened per connection: unplugging ends it (read reports kClosed) and the link
// asks its PortOpener for a new one. Opening errors throw PortError with the reason.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cathlab/rig/box.hpp"

namespace cathlab::rig {

class PortError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class IoStatus : std::uint8_t {
  kOk,       // bytes moved
  kTimeout,  // nothing within the timeout
  kClosed,   // the other end went away (unplug, pty master closed): the port is done
  kError,    // any other failure: the port is done
};

struct IoResult {
  IoStatus status{IoStatus::kOk};
  std::size_t bytes{0};
};

class BytePort {
 public:
  virtual ~BytePort() = default;
  // waits up to timeout_ms for at least one byte and returns what is there (up to cap)
  virtual IoResult read(std::uint8_t* buf, std::size_t cap, int timeout_ms) = 0;
  // writes all n bytes within timeout_ms, or fails
  virtual IoResult write(const std::uint8_t* data, std::size_t n, int timeout_ms) = 0;
  // drops whatever was received but not yet read (stale bytes from before this connection)
  virtual void flush_input() = 0;
  virtual std::string name() const = 0;
  // reason of the last kClosed / kError
  virtual std::string last_error() const = 0;
};

// called for every (re)connect; throws PortError when the rig is not there
using PortOpener = std::function<std::unique_ptr<BytePort>()>;

// the F411 board's USART1 rate (box.hpp): a box built from this repository needs no --baud
constexpr int kDefaultBaud = box::kBaud;

// what both system ports keep: the name they were opened by and the reason of their last failure;
// not copyable (each owns an open device)
class NamedPort : public BytePort {
 public:
  NamedPort(const NamedPort&) = delete;
  NamedPort& operator=(const NamedPort&) = delete;
  std::string name() const override { return name_; }
  std::string last_error() const override { return error_; }

 protected:
  explicit NamedPort(std::string name) : name_(std::move(name)) {}
  std::string name_;
  std::string error_;
};

// POSIX tty / pty, raw 8N1
class PosixPort final : public NamedPort {
 public:
  explicit PosixPort(const std::string& path, int baud = kDefaultBaud);
  ~PosixPort() override;
  IoResult read(std::uint8_t* buf, std::size_t cap, int timeout_ms) override;
  IoResult write(const std::uint8_t* data, std::size_t n, int timeout_ms) override;
  void flush_input() override;
  int fd() const { return fd_; }

 private:
  int fd_{-1};
};

// libserialport, raw 8N1 without flow control
class SerialPort final : public NamedPort {
 public:
  explicit SerialPort(const std::string& name, int baud = kDefaultBaud);
  ~SerialPort() override;
  IoResult read(std::uint8_t* buf, std::size_t cap, int timeout_ms) override;
  IoResult write(const std::uint8_t* data, std::size_t n, int timeout_ms) override;
  void flush_input() override;

 private:
  void* port_{nullptr};  // struct sp_port*
};

struct UsbId {
  int vid;
  int pid;
  const char* bridge;
};
// bridges the box may carry
inline constexpr UsbId kRigBridges[] = {
    {0x10c4, 0xea60, "Silicon Labs CP2102N"},
    {0x0403, 0x6015, "FTDI FT231X"},
};

struct PortInfo {
  std::string name;         // e.g. /dev/ttyUSB0
  std::string description;  // libserialport's description
  std::string usb_serial;   // empty if not USB
  int usb_vid{-1};
  int usb_pid{-1};
  const char* bridge{nullptr};  // matching entry of kRigBridges, or nullptr
};

// every serial port libserialport sees (ptys are not among them)
std::vector<PortInfo> list_serial_ports();

// the ports whose VID/PID is a known rig bridge
std::vector<PortInfo> find_rig_ports();

enum class PortKind : std::uint8_t { kAuto, kSerial, kPosix };

struct PortSpec {
  std::string path;        // empty: pick the rig by VID/PID
  PortKind kind{PortKind::kAuto};
  int baud{kDefaultBaud};
};

// opens one port: an empty path picks the single rig bridge found by VID/PID; kAuto uses
// libserialport for ports it knows and PosixPort for everything else (ptys, symlinks)
std::unique_ptr<BytePort> open_port(const PortSpec& spec);

// an opener for the link that re-resolves the spec on every reconnect
inline PortOpener port_opener(PortSpec spec) {
  return [spec] { return open_port(spec); };
}

}  // namespace cathlab::rig
