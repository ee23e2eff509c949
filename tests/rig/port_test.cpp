// the port layer on ptys (PosixPort), and what libserialport does with them
#include "cathlab/rig/port.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "cathlab/rig/pty.hpp"
#include "cathlab/rig/sim_rig.hpp"

namespace cathlab::rig {
namespace {

TEST(PosixPort, MovesBytesBothWaysOnAPty) {
  Pty pty;
  PosixPort port(pty.slave_path());
  const std::uint8_t out[] = {0x00, 0x11, 0x0a, 0x0d, 0x03, 0x7f, 0xff};  // bytes a cooked tty would mangle
  ASSERT_EQ(port.write(out, sizeof out, 100).status, IoStatus::kOk);
  std::uint8_t got[16] = {};
  ssize_t n = 0;
  for (int i = 0; i < 100 && n < static_cast<ssize_t>(sizeof out); ++i) {
    const ssize_t r = ::read(pty.master_fd(), got + n, sizeof got - static_cast<std::size_t>(n));
    if (r > 0) n += r;
    else usleep(1000);
  }
  ASSERT_EQ(n, static_cast<ssize_t>(sizeof out));
  EXPECT_EQ(std::memcmp(got, out, sizeof out), 0);

  ASSERT_EQ(::write(pty.master_fd(), out, sizeof out), static_cast<ssize_t>(sizeof out));
  std::size_t m = 0;
  for (int i = 0; i < 10 && m < sizeof out; ++i) {
    const IoResult r = port.read(got + m, sizeof got - m, 50);
    ASSERT_NE(r.status, IoStatus::kClosed);
    m += r.bytes;
  }
  ASSERT_EQ(m, sizeof out);
  EXPECT_EQ(std::memcmp(got, out, sizeof out), 0);
}

TEST(PosixPort, TimesOutWhenQuiet) {
  Pty pty;
  PosixPort port(pty.slave_path());
  std::uint8_t b[4];
  const IoResult r = port.read(b, sizeof b, 10);
  EXPECT_EQ(r.status, IoStatus::kTimeout);
  EXPECT_EQ(r.bytes, 0u);
}

TEST(PosixPort, ReportsClosedWhenThePeerGoesAway) {
  Pty pty;
  PosixPort port(pty.slave_path());
  pty.close();
  std::uint8_t b[4];
  IoResult r{};
  for (int i = 0; i < 10 && r.status != IoStatus::kClosed; ++i) r = port.read(b, sizeof b, 20);
  EXPECT_EQ(r.status, IoStatus::kClosed) << port.last_error();
}

TEST(PosixPort, AHungUpPtyReadsClosedAndCannotBeReopened) {
  Pty pty;
  const std::string path = pty.slave_path();
  PosixPort port(path);
  pty.hangup();
  std::uint8_t b[4];
  IoResult r{};
  for (int i = 0; i < 10 && r.status != IoStatus::kClosed; ++i) r = port.read(b, sizeof b, 20);
  EXPECT_EQ(r.status, IoStatus::kClosed);
  // the number is still ours: opening the old path fails instead of reaching another pty
  EXPECT_THROW(PosixPort again(path), PortError);
}

TEST(PosixPort, OpenErrorsSayWhy) {
  try {
    PosixPort p("/dev/nonexistent-cathlab-rig");
    FAIL();
  } catch (const PortError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/nonexistent-cathlab-rig"), std::string::npos);
  }
  try {
    PosixPort p("/dev/null");
    FAIL();
  } catch (const PortError& e) {
    EXPECT_NE(std::string(e.what()).find("not a tty"), std::string::npos) << e.what();
  }
  Pty pty;
  EXPECT_THROW(PosixPort(pty.slave_path(), 12345), PortError);
}

TEST(SerialPort, LibserialportCannotOpenAPty) {
  // the fact the port layer is built around: a pty is not a /sys/class/tty device
  Pty pty;
  EXPECT_THROW(SerialPort(pty.slave_path()), PortError);
}

TEST(OpenPort, AutoPicksTermiosForAPtyAndFollowsSymlinks) {
  Pty pty;
  char tmpl[] = "/tmp/cathlab-rig-test-XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string link = std::string(tmpl) + "/rig";
  update_symlink(link, pty.slave_path());
  auto port = open_port({link, PortKind::kAuto, kDefaultBaud});
  ASSERT_NE(dynamic_cast<PosixPort*>(port.get()), nullptr);
  EXPECT_EQ(port->name(), link);
  port.reset();
  ::unlink(link.c_str());
  ::rmdir(tmpl);
}

std::string refusal(const std::string& link) {
  try {
    SimRigConfig sc;
    sc.symlink = link;
    SimRig sim(sc);
  } catch (const PortError& e) {
    return e.what();
  }
  return "";
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

TEST(SimRigLink, RefusesToReplaceAnythingButItsOwnStaleLink) {
  char tmpl[] = "/tmp/cathlab-rig-link-XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  // a regular file: refused, and still there with its contents
  const std::string file = dir + "/notes.txt";
  std::ofstream(file) << "keep me\n";
  const std::string f = refusal(file);
  EXPECT_NE(f.find(file + " exists and is not a symlink"), std::string::npos) << f;
  EXPECT_EQ(slurp(file), "keep me\n");
  // a directory
  const std::string sub = dir + "/sub";
  ASSERT_EQ(::mkdir(sub.c_str(), 0700), 0);
  EXPECT_NE(refusal(sub).find("is a directory"), std::string::npos) << refusal(sub);
  // a live link: another simulated rig's pty
  {
    Pty other;
    const std::string live = dir + "/live";
    ASSERT_EQ(::symlink(other.slave_path().c_str(), live.c_str()), 0);
    const std::string l = refusal(live);
    EXPECT_NE(l.find("live link to " + other.slave_path()), std::string::npos) << l;
    char buf[256] = {};
    ASSERT_GT(::readlink(live.c_str(), buf, sizeof buf - 1), 0);
    EXPECT_EQ(std::string(buf), other.slave_path());  // untouched
    ::unlink(live.c_str());
  }
  // a link to something that is not a pty
  const std::string elsewhere = dir + "/elsewhere";
  ASSERT_EQ(::symlink(file.c_str(), elsewhere.c_str()), 0);
  EXPECT_NE(refusal(elsewhere).find("not to a pty"), std::string::npos) << refusal(elsewhere);
  // a stale link (its pty is gone): replaced, and the simulated rig can be reached through it
  const std::string stale = dir + "/rig";
  std::string gone;
  {
    Pty old;
    gone = old.slave_path();
  }
  ASSERT_EQ(::symlink(gone.c_str(), stale.c_str()), 0);
  struct stat st{};
  if (::stat(gone.c_str(), &st) != 0) {  // the pty number may have been taken again meanwhile
    SimRigConfig sc;
    sc.symlink = stale;
    SimRig sim(sc);
    char buf[256] = {};
    ASSERT_GT(::readlink(stale.c_str(), buf, sizeof buf - 1), 0);
    EXPECT_EQ(std::string(buf).rfind("/dev/pts/", 0), 0u);
    EXPECT_NO_THROW(PosixPort p(stale));
  }
  ::unlink(stale.c_str());
  ::unlink(elsewhere.c_str());
  ::unlink(file.c_str());
  ::rmdir(sub.c_str());
  ::rmdir(tmpl);
}

TEST(OpenPort, ListingPortsWorksAndUnknownBridgesAreNotRigs) {
  const auto all = list_serial_ports();
  for (const auto& p : all) {
    EXPECT_FALSE(p.name.empty());
    if (p.bridge == nullptr) continue;
    bool known = false;
    for (const auto& b : kRigBridges) known = known || (b.vid == p.usb_vid && b.pid == p.usb_pid);
    EXPECT_TRUE(known);
  }
  if (find_rig_ports().empty()) {
    try {
      open_port({});
      FAIL();
    } catch (const PortError& e) {
      EXPECT_NE(std::string(e.what()).find("10c4:ea60"), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace cathlab::rig
