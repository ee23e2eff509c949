// PosixPort: a raw termios fd. Works for ttys and ptys; a pty whose master closed reports
// POLLHUP / EIO on read, which is how an "unplug" of the simulated rig shows up.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "cathlab/rig/port.hpp"

namespace cathlab::rig {
namespace {

speed_t baud_constant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    default: return B0;
  }
}

std::string errno_text(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

}  // namespace

PosixPort::PosixPort(const std::string& path, int baud) : NamedPort(path) {
  const speed_t speed = baud_constant(baud);
  if (speed == B0) throw PortError(path + ": unsupported baud rate " + std::to_string(baud));
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw PortError(path + ": " + std::strerror(errno));
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0) {
    const std::string e = errno_text("tcgetattr");
    ::close(fd_);
    fd_ = -1;
    throw PortError(path + ": not a tty (" + e + ")");
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd_, TCSANOW, &tio) != 0) {
    const std::string e = errno_text("tcsetattr");
    ::close(fd_);
    fd_ = -1;
    throw PortError(path + ": " + e);
  }
}

PosixPort::~PosixPort() {
  if (fd_ >= 0) ::close(fd_);
}

IoResult PosixPort::read(std::uint8_t* buf, std::size_t cap, int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r < 0) {
    if (errno == EINTR) return {IoStatus::kTimeout, 0};
    error_ = errno_text("poll");
    return {IoStatus::kError, 0};
  }
  if (r == 0) return {IoStatus::kTimeout, 0};
  // read even on POLLHUP: bytes sent just before the hangup are still worth having
  const ssize_t n = ::read(fd_, buf, cap);
  if (n > 0) return {IoStatus::kOk, static_cast<std::size_t>(n)};
  if (n == 0) {
    error_ = "end of file (peer closed)";
    return {IoStatus::kClosed, 0};
  }
  if (errno == EAGAIN || errno == EINTR) {
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) {
      error_ = "hangup";
      return {IoStatus::kClosed, 0};
    }
    return {IoStatus::kTimeout, 0};
  }
  if (errno == EIO || errno == ENXIO || errno == ENODEV) {
    error_ = errno_text("read") + " (unplugged or peer closed)";
    return {IoStatus::kClosed, 0};
  }
  error_ = errno_text("read");
  return {IoStatus::kError, 0};
}

IoResult PosixPort::write(const std::uint8_t* data, std::size_t n, int timeout_ms) {
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::milliseconds(timeout_ms);
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd_, data + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) {
      error_ = errno_text("write");
      const bool gone = errno == EIO || errno == ENXIO || errno == ENODEV || errno == EPIPE;
      return {gone ? IoStatus::kClosed : IoStatus::kError, done};
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now()).count();
    if (left <= 0) return {IoStatus::kTimeout, done};
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, static_cast<int>(left));
  }
  return {IoStatus::kOk, done};
}

void PosixPort::flush_input() { ::tcflush(fd_, TCIFLUSH); }

}  // namespace cathlab::rig
