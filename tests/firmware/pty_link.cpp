#include "pty_link.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

namespace bench {

PtyLink::~PtyLink() {
  if (fd_ >= 0) ::close(fd_);
}

bool PtyLink::open(const std::string& path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd_ < 0) {
    error_ = "open " + path + ": " + std::strerror(errno);
    return false;
  }
  termios t{};
  if (tcgetattr(fd_, &t) != 0) {
    error_ = "tcgetattr " + path + ": " + std::strerror(errno);
    return false;
  }
  cfmakeraw(&t);  // 8N1, no echo, no line discipline, no flow control
  t.c_cflag |= CLOCAL | CREAD;
  cfsetispeed(&t, B3000000);  // the real box's rate; a pty ignores it
  cfsetospeed(&t, B3000000);
  if (tcsetattr(fd_, TCSANOW, &t) != 0) {
    error_ = "tcsetattr " + path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

long PtyLink::read_some(std::uint8_t* buf, std::size_t cap, int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r < 0) {
    if (errno == EINTR) return 0;
    error_ = std::string("poll: ") + std::strerror(errno);
    return -1;
  }
  if (r == 0) return 0;
  const ssize_t n = ::read(fd_, buf, cap);
  if (n < 0) {
    if (errno == EAGAIN || errno == EINTR) return 0;
    error_ = std::string("read: ") + std::strerror(errno);
    return -1;
  }
  return static_cast<long>(n);
}

bool PtyLink::write_all(const std::uint8_t* data, std::size_t n) {
  std::size_t off = 0;
  while (off < n) {
    const ssize_t w = ::write(fd_, data + off, n - off);
    if (w < 0) {
      if (errno == EAGAIN || errno == EINTR) {
        pollfd p{fd_, POLLOUT, 0};
        ::poll(&p, 1, 100);
        continue;
      }
      error_ = std::string("write: ") + std::strerror(errno);
      return false;
    }
    off += static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace bench
