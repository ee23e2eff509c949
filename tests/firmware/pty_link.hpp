// pty_link — the smallest host serial link the bench test needs: open a tty path (the pty qemu
// created for the board's USART), raw 8N1 via POSIX termios, non-blocking read with a timeout,
// blocking-until-written write. Kept apart so the host rig library (cathlab_rig) can replace it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace bench {

class PtyLink {
 public:
  PtyLink() = default;
  PtyLink(const PtyLink&) = delete;
  PtyLink& operator=(const PtyLink&) = delete;
  ~PtyLink();

  // opens and configures the tty; on failure returns false and error() says why
  bool open(const std::string& path);
  // reads what is there, waiting up to timeout_ms for the first byte; returns bytes read (0 on
  // timeout, -1 on error)
  long read_some(std::uint8_t* buf, std::size_t cap, int timeout_ms);
  // writes all n bytes (waits for room); false on error
  bool write_all(const std::uint8_t* data, std::size_t n);
  const std::string& error() const { return error_; }

 private:
  int fd_{-1};
  std::string error_;
};

}  // namespace bench
