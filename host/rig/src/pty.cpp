#include "cathlab/rig/pty.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cathlab/rig/port.hpp"

namespace cathlab::rig {

Pty::Pty() {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master_ < 0) throw PortError(std::string("posix_openpt: ") + std::strerror(errno));
  char name[128];
  if (::grantpt(master_) != 0 || ::unlockpt(master_) != 0 || ::ptsname_r(master_, name, sizeof name) != 0) {
    const std::string e = std::strerror(errno);
    close();
    throw PortError("pty setup: " + e);
  }
  slave_path_ = name;
  slave_hold_ = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave_hold_ < 0) {
    const std::string e = std::strerror(errno);
    close();
    throw PortError(slave_path_ + ": " + e);
  }
  termios tio{};
  ::tcgetattr(slave_hold_, &tio);
  ::cfmakeraw(&tio);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::tcsetattr(slave_hold_, TCSANOW, &tio);
  ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
}

Pty::~Pty() { close(); }

void Pty::close() {
  if (slave_hold_ >= 0) ::close(slave_hold_);
  if (master_ >= 0) ::close(master_);
  slave_hold_ = -1;
  master_ = -1;
}

void Pty::hangup() {
  if (master_ >= 0) ::close(master_);
  master_ = -1;
}

void check_link_replaceable(const std::string& link) {
  struct stat st{};
  if (::lstat(link.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw PortError(link + ": " + std::strerror(errno));
  }
  const std::string keep = ": refusing to replace it (remove it yourself, or choose another --link)";
  if (S_ISDIR(st.st_mode)) throw PortError(link + " is a directory" + keep);
  if (!S_ISLNK(st.st_mode)) throw PortError(link + " exists and is not a symlink" + keep);
  char buf[4096];
  const ssize_t n = ::readlink(link.c_str(), buf, sizeof buf - 1);
  if (n < 0) throw PortError(link + ": readlink: " + std::strerror(errno));
  const std::string target(buf, static_cast<std::size_t>(n));
  struct stat t{};
  const bool exists = ::stat(target.c_str(), &t) == 0;
  if (target.rfind("/dev/pts/", 0) != 0) throw PortError(link + " is a link to " + target + ", not to a pty" + keep);
  if (exists) {
    throw PortError(link + " is a live link to " + target + " (another simulated rig running?)" + keep);
  }
}

void update_symlink(const std::string& link, const std::string& target) {
  const std::string tmp = link + ".tmp";
  // the temporary name is this tool's: only a symlink left there by an earlier run is removed
  struct stat st{};
  if (::lstat(tmp.c_str(), &st) == 0) {
    if (!S_ISLNK(st.st_mode)) throw PortError(tmp + " exists and is not a symlink: refusing to replace it");
    ::unlink(tmp.c_str());
  }
  if (::symlink(target.c_str(), tmp.c_str()) != 0) {
    throw PortError("symlink " + tmp + ": " + std::strerror(errno));
  }
  if (::rename(tmp.c_str(), link.c_str()) != 0) {
    throw PortError("rename " + tmp + " -> " + link + ": " + std::strerror(errno));
  }
}

}  // namespace cathlab::rig
