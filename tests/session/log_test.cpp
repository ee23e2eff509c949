// the session log: hex floats round-trip bit for bit; bad lines name the line and the field
#include "cathlab/session/log.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <gtest/gtest.h>

namespace cathlab::session {
namespace {

SessionLog sample_log() {
  SessionLog log;
  log.scene = "builtin:straight_tube";
  log.catheters = {"straight", "angled"};
  log.width = 64;
  log.height = 48;
  log.frame_hz = 15.0;
  for (int i = 0; i < 3; ++i) {
    StepRecord s;
    s.step = i;
    s.catheter = i == 2 ? 1 : 0;
    s.reset = i == 2;
    s.target_inserted_m = 0.02 + 0.1 / 3.0 * i;  // not representable in decimal with few digits
    s.target_twist_rad = std::nextafter(0.7, 1.0) * i;
    s.inputs = 3;
    s.rig_seq = 100 + i;
    s.tip_W = {1.0 / 7.0, -2.0 / 3.0, std::sqrt(2.0) * i};
    log.steps.push_back(s);
  }
  FrameRecord f;
  f.frame = 0;
  f.t_s = 1.0 / 15.0;
  f.step = 2;
  f.fluoro = true;
  f.carm.lao_rad = 0.5235987755982988;
  f.carm.isocentre_m = {0.01, -0.02, 0.3 / 7};
  f.link = render::LinkStatus::kStale;
  f.rig_status = 0x14;  // command rejected + sample overrun
  log.frames.push_back(f);
  log.trajectory_hash = 0x0123456789abcdefull;
  return log;
}

TEST(SessionLog, RoundTripIsBitExact) {
  const SessionLog a = sample_log();
  const auto path = (std::filesystem::temp_directory_path() / "cathlab_session_log_test.log").string();
  write_log(path, a);
  const SessionLog b = read_log(path);
  std::filesystem::remove(path);
  ASSERT_EQ(b.steps.size(), a.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_EQ(b.steps[i].target_inserted_m, a.steps[i].target_inserted_m);
    EXPECT_EQ(b.steps[i].target_twist_rad, a.steps[i].target_twist_rad);
    EXPECT_EQ(b.steps[i].tip_W, a.steps[i].tip_W);
    EXPECT_EQ(b.steps[i].catheter, a.steps[i].catheter);
    EXPECT_EQ(b.steps[i].reset, a.steps[i].reset);
  }
  ASSERT_EQ(b.frames.size(), 1u);
  EXPECT_EQ(b.frames[0].carm, a.frames[0].carm);
  EXPECT_EQ(b.frames[0].t_s, a.frames[0].t_s);
  EXPECT_EQ(b.frames[0].link, render::LinkStatus::kStale);
  EXPECT_EQ(b.frames[0].rig_status, 0x14u);
  EXPECT_EQ(b.catheters, a.catheters);
  EXPECT_EQ(b.trajectory_hash, a.trajectory_hash);
  EXPECT_EQ(b.wall_friction, 0.0);
  // a run with friction keeps it (the replay must run the same physics); a log without the
  // line is frictionless
  SessionLog c = a;
  c.wall_friction = 0.1 + 1.0 / 3.0;
  write_log(path, c);
  EXPECT_EQ(read_log(path).wall_friction, c.wall_friction);
  std::filesystem::remove(path);
}

TEST(SessionLog, JournalStreamsAndADeadRunLeavesATruncatedLog) {
  const SessionLog a = sample_log();
  const auto path = (std::filesystem::temp_directory_path() / "cathlab_session_journal_test.log").string();
  {
    // finished: the same records as write_log, steps and frames interleaved
    LogJournal j;
    j.open(path, a);
    j.step(a.steps[0]);
    j.step(a.steps[1]);
    j.step(a.steps[2]);
    j.frame(a.frames[0]);
    j.finish(a.trajectory_hash);
    const SessionLog b = read_log(path);
    EXPECT_FALSE(b.truncated);
    ASSERT_EQ(b.steps.size(), 3u);
    EXPECT_EQ(b.steps[1].target_inserted_m, a.steps[1].target_inserted_m);
    ASSERT_EQ(b.frames.size(), 1u);
    EXPECT_EQ(b.frames[0].carm, a.frames[0].carm);
    EXPECT_EQ(b.trajectory_hash, a.trajectory_hash);
  }
  {
    // the run dies after two steps were flushed: no trajectory line
    LogJournal j;
    j.open(path, a);
    j.step(a.steps[0]);
    j.step(a.steps[1]);
    j.flush();
  }  // closed without finish(), as a killed process leaves it (its buffer was flushed)
  EXPECT_THROW(read_log(path), std::runtime_error);  // not silently taken as complete
  const SessionLog t = read_log(path, true);
  EXPECT_TRUE(t.truncated);
  ASSERT_EQ(t.steps.size(), 2u);
  EXPECT_EQ(t.steps[1].tip_W, a.steps[1].tip_W);
  // and half a line at the end (power lost mid-write) is dropped, the rest kept
  {
    std::FILE* f = std::fopen(path.c_str(), "a");
    ASSERT_NE(f, nullptr);
    std::fputs("s 2 1 1 0x1.47a", f);
    std::fclose(f);
  }
  const SessionLog u = read_log(path, true);
  EXPECT_TRUE(u.truncated);
  EXPECT_EQ(u.steps.size(), 2u);
  std::filesystem::remove(path);
}

void expect_error(const std::string& text, const std::string& needle) {
  try {
    parse_log(text, "t.log");
    ADD_FAILURE() << "no error for: " << text;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(SessionLog, AFrameLineWithoutTheRigStatusReadsAsNone) {
  const SessionLog log = parse_log("cathlab-session-log 1\nscene builtin:y_tube\ncatheters straight\n"
                                   "s 0 0 0 0 0 0 0 0 0 0\nf 0 0 0 1 0 0 0 0 0.25 0 0 0 1\ntrajectory 0\n",
                                   "t.log", false);
  ASSERT_EQ(log.frames.size(), 1u);
  EXPECT_EQ(log.frames[0].rig_status, 0u);
}

TEST(SessionLog, BadInputNamesLineAndField) {
  const std::string head = "cathlab-session-log 1\nscene builtin:y_tube\ncatheters straight\n";
  expect_error("hello\n", "t.log:1: not a cathlab session log");
  expect_error("cathlab-session-log 2\nscene builtin:y_tube\n", "t.log:1: session log version 2 is newer than this cathlab reads (version 1): update cathlab");
  expect_error("cathlab-session-log 0\n", "t.log:1: session log version 0 is not one this cathlab reads");
  expect_error(head + "s 0 0 0 0x1p-4 zz 0 0 0 0 0\ntrajectory 0\n", "t.log:4: field 'target_twist_rad'");
  expect_error(head + "s 0 5 0 0 0 0 0 0 0 0\ntrajectory 0\n", "field 'catheter' out of range");
  expect_error(head + "s 1 0 0 0 0 0 0 0 0 0\ntrajectory 0\n", "field 'step' out of order");
  expect_error(head + "s 0 0 0 0 0 0 0 0 0\n", "missing field 'tip_z'");
  expect_error(head + "s 0 0 0 nan 0 0 0 0 0 0\n", "not a finite number");
  expect_error(head + "f 0 0 3 1 0 0 0 0 0.25 0 0 0 1\ntrajectory 0\n", "refers to a step not in the log");
  expect_error(head, "no 'trajectory' line");
  expect_error(head + "friction -0.1\ntrajectory 0\n", "field 'wall_friction' must be >= 0");
  expect_error(head + "s 0 0 0 0 0 0 0 0 0 0\nf 0 0 0 1 0 0 0 0 0.25 0 0 0 1 -3\ntrajectory 0\n",
               "field 'rig_status' out of range");
  expect_error(head + "friction x\ntrajectory 0\n", "field 'wall_friction' is not a finite number");
}

}  // namespace
}  // namespace cathlab::session
