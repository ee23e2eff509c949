// log — the session log: everything that went into a run, so it replays exactly.
//
//   cathlab-session-log 1
//   scene builtin:aortic_arch_I
//   catheters angled cobra            (the catheter list; index 0 is the start)
//   image 512 512 15                  (width, height, frame rate)
//   s <step> <catheter> <reset> <target_inserted_m> <target_twist_rad> <inputs> <rig_seq> <tip x y z>
//   f <frame> <t_s> <step> <fluoro> <inject> <roadmap> <lao> <cranial> <field> <iso x y z> <link> [<rig_status>]
//                                     (rig_status: StatusBit flags; absent = 0, as in logs without it)
//   trajectory <fnv1a hex>
//
// A live run streams the log as it goes (LogJournal: "s" and "f" lines interleaved, every
// "f" after the "s" line of its step, flushed about once a second), and the trajectory line
// comes last. A run that dies (power, kill -9, a crash) leaves a log without it: parse_log
// reads such a truncated log up to its last whole line and marks it `truncated`, so the
// session up to ~1 s before its end is still there and still replays (step by step; the hash
// is not known).
//
// Doubles are C99 hex floats (%a), so a value read back is the value written, bit for bit.
// An "s" line is one call of Engine::set_target (after a catheter change / reset when those
// columns say so); an "f" line is one rendered frame and the step whose result it showed. The
// engine is deterministic, so replaying the "s" lines gives the same trajectory; the
// trajectory hash (over every active node after every step) proves it.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cathlab/render/carm.hpp"
#include "cathlab/render/hud.hpp"

namespace cathlab::session {

constexpr int kSessionLogVersion = 1;  // the format this build writes and reads

struct StepRecord {
  std::int64_t step = 0;
  int catheter = 0;            // index into SessionLog::catheters
  bool reset = false;          // engine rebuilt / reset before this step
  double target_inserted_m = 0.0;
  double target_twist_rad = 0.0;
  std::uint32_t inputs = 0;    // rig pedal levels
  std::uint32_t rig_seq = 0;
  Eigen::Vector3d tip_W = Eigen::Vector3d::Zero();  // engine tip after the step (scene frame) [m]
};

struct FrameRecord {
  std::int64_t frame = 0;
  double t_s = 0.0;
  std::int64_t step = -1;      // the step whose snapshot this frame showed (-1: before any)
  bool fluoro = false, inject = false, roadmap = false;
  render::CArmPose carm;
  render::LinkStatus link = render::LinkStatus::kNone;
  std::uint32_t rig_status = 0;  // the device's sticky status bits the frame's HUD showed
};

struct SessionLog {
  std::string scene;
  std::vector<std::string> catheters;
  int width = 512, height = 512;
  double frame_hz = 15.0;
  double wall_friction = 0.0;  // nav::Settings::wall_friction of the run ("friction" line; logs
                               // from before it have none: frictionless)
  std::vector<StepRecord> steps;
  std::vector<FrameRecord> frames;
  std::uint64_t trajectory_hash = 0;
  bool truncated = false;  // read from a log without its trajectory line (the run died)
};

void write_log(const std::string& path, const SessionLog& log);   // throws std::runtime_error
// throw naming line and field. A log without the trajectory line is read up to its last whole
// line (`truncated`) when allow_truncated, else it is an error.
SessionLog read_log(const std::string& path, bool allow_truncated = false);
SessionLog parse_log(const std::string& text, const std::string& origin = "log", bool allow_truncated = false);

// the log written while the run goes: header at open, records appended in order, flush() to
// the disk (the caller's cadence), finish() writes the trajectory line and closes. Not thread
// safe: one writer (the session's frame loop).
class LogJournal {
 public:
  LogJournal() = default;
  ~LogJournal();
  LogJournal(const LogJournal&) = delete;
  LogJournal& operator=(const LogJournal&) = delete;
  // writes the header of `head` (scene, catheters, image, friction); throws std::runtime_error
  void open(const std::string& path, const SessionLog& head);
  bool is_open() const { return f_ != nullptr; }
  void step(const StepRecord& s);
  void frame(const FrameRecord& r);
  void flush();
  // the trajectory line; the file is complete. Throws if a write failed on the way.
  void finish(std::uint64_t trajectory_hash);

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  bool failed_ = false;
};

// FNV-1a over the exact bits of a span of doubles, chained
std::uint64_t fnv1a(std::uint64_t h, const double* v, std::size_t n);
constexpr std::uint64_t kFnvOffset = 1469598103934665603ull;

}  // namespace cathlab::session
