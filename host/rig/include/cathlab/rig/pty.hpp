// pty — a pseudo-terminal pair for the simulated rig: the device side holds the master, the
// host opens the slave path like a serial port (through PosixPort).
//
// The pair is put in raw mode here, before any host opens it: a fresh pty echoes, and echoed
// device frames would come back to the device as (valid-CRC) host commands. The master keeps
// a slave descriptor open itself so that writes never fail while no host is attached (the
// bytes queue in the line discipline; the host flushes them on connect). Closing the Pty is
// what an unplug looks like to the host: its reads report a hangup.
#pragma once

#include <string>

namespace cathlab::rig {

class Pty {
 public:
  Pty();  // throws PortError
  ~Pty();
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;

  int master_fd() const { return master_; }  // non-blocking
  const std::string& slave_path() const { return slave_path_; }
  void close();
  // closes the master only: the host's reads hang up as with close(), but the slave number
  // stays reserved until this object goes, so a host holding the old path cannot open a
  // stranger's pty that reused the number
  void hangup();
  bool is_open() const { return master_ >= 0; }

 private:
  int master_{-1};
  int slave_hold_{-1};
  std::string slave_path_;
};

// points `link` at `target` (atomic rename of a fresh symlink), so a host can always open the
// same name while the simulated rig is unplugged and replugged on a new pty
void update_symlink(const std::string& link, const std::string& target);

// throws PortError naming `link` unless nothing is there or it is a stale link of a simulated
// rig (a symlink to a pty device, /dev/pts/N, that no longer exists): a file, a directory or a
// live link (another simulator's pty, or anything that exists) is never replaced
void check_link_replaceable(const std::string& link);

}  // namespace cathlab::rig
