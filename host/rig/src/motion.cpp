#include "cathlab/rig/motion.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace cathlab::rig {

bool DemoMotion::at(TimeUs t_us, MotionSample& out) {
  const double t = static_cast<double>(t_us) * 1e-6;
  out.insertion_counts = std::llround(amp_ * std::sin(2.0 * std::numbers::pi * t / period_s_));
  out.twist_counts = std::llround(twist_rate_ * t);
  out.inputs = 0;
  return true;
}

std::vector<ScriptSegment> parse_motion_script(const std::string& text, const std::string& origin) {
  std::vector<ScriptSegment> out;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    std::string tok[5];
    int n = 0;
    while (n < 5 && ls >> tok[n]) ++n;
    if (n == 0) continue;
    const std::string where = origin + ":" + std::to_string(lineno) + ": ";
    if (n < 3 || n > 4) throw std::runtime_error(where + "expected '<duration_s> <insertion_mm_per_s> <twist_deg_per_s> [pedals]'");
    auto num = [&](const std::string& s, const char* field) {
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(s, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != s.size() || !std::isfinite(v)) throw std::runtime_error(where + field + ": not a number: '" + s + "'");
      return v;
    };
    ScriptSegment seg;
    seg.duration_s = num(tok[0], "duration_s");
    if (seg.duration_s <= 0.0) throw std::runtime_error(where + "duration_s: must be > 0");
    seg.insertion_mm_per_s = num(tok[1], "insertion_mm_per_s");
    seg.twist_deg_per_s = num(tok[2], "twist_deg_per_s");
    if (n == 4 && tok[3] != "-") {
      for (const char ch : tok[3]) {
        if (ch == 'f') seg.inputs |= cathlab_rig_InputBit_INPUT_PEDAL_FLUORO;
        else if (ch == 'c') seg.inputs |= cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST;
        else throw std::runtime_error(where + "pedals: use '-', 'f', 'c' or 'fc', not '" + tok[3] + "'");
      }
    }
    out.push_back(seg);
  }
  if (out.empty()) throw std::runtime_error(origin + ": no motion segments");
  return out;
}

std::vector<ScriptSegment> load_motion_script(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_motion_script(ss.str(), path);
}

ScriptMotion::ScriptMotion(std::vector<ScriptSegment> segments, double mm_per_count, double rad_per_count, bool loop)
    : seg_(std::move(segments)), mm_per_count_(mm_per_count), rad_per_count_(rad_per_count), loop_(loop) {
  if (seg_.empty()) throw std::invalid_argument("ScriptMotion: no segments");
  if (!(mm_per_count_ > 0.0) || !(rad_per_count_ > 0.0)) throw std::invalid_argument("ScriptMotion: scales must be > 0");
  double t = 0.0;
  double ins = 0.0;
  double tw = 0.0;
  for (const auto& s : seg_) {
    start_s_.push_back(t);
    start_ins_.push_back(ins);
    start_tw_.push_back(tw);
    t += s.duration_s;
    ins += s.insertion_mm_per_s * s.duration_s / mm_per_count_;
    tw += s.twist_deg_per_s * (std::numbers::pi / 180.0) * s.duration_s / rad_per_count_;
  }
  total_s_ = t;
  end_ins_ = ins;
  end_tw_ = tw;
}

bool ScriptMotion::at(TimeUs t_us, MotionSample& out) {
  double t = static_cast<double>(t_us) * 1e-6;
  bool more = true;
  double laps = 0.0;
  if (t >= total_s_) {
    if (loop_) {
      // a looped script continues from where its last lap ended (no jump back to the start)
      laps = std::floor(t / total_s_);
      t -= laps * total_s_;
    } else {
      t = total_s_;
      more = false;
    }
  }
  std::size_t k = seg_.size() - 1;
  while (k > 0 && start_s_[k] > t) --k;
  const auto& s = seg_[k];
  const double dt = std::min(t - start_s_[k], s.duration_s);
  out.insertion_counts = std::llround(laps * end_ins_ + start_ins_[k] + s.insertion_mm_per_s * dt / mm_per_count_);
  out.twist_counts = std::llround(laps * end_tw_ + start_tw_[k] +
                                  s.twist_deg_per_s * (std::numbers::pi / 180.0) * dt / rad_per_count_);
  out.inputs = s.inputs;
  return more;
}

RecordedMotion::RecordedMotion(std::vector<RigSample> samples, bool loop) : s_(std::move(samples)), loop_(loop) {
  if (s_.empty()) throw std::invalid_argument("RecordedMotion: empty recording");
  std::int64_t i = 0;
  std::int64_t t = 0;
  ins_.push_back(0);
  tw_.push_back(0);
  for (std::size_t k = 1; k < s_.size(); ++k) {
    // across an epoch change the recorded rig re-zeroed; the replayed rig holds instead
    if (s_[k].epoch == s_[k - 1].epoch) {
      i += count_delta(s_[k - 1].insertion, s_[k].insertion);
      t += count_delta(s_[k - 1].twist, s_[k].twist);
    }
    ins_.push_back(i);
    tw_.push_back(t);
  }
}

bool RecordedMotion::at(TimeUs t_us, MotionSample& out) {
  const TimeUs t0 = s_.front().t_us;
  const TimeUs span = s_.back().t_us - t0;
  bool more = true;
  TimeUs t = t_us;
  if (t > span) {
    if (loop_ && span > 0) {
      t %= span;
      i_ = 0;
    } else {
      t = span;
      more = false;
    }
  }
  if (i_ > 0 && s_[i_].t_us - t0 > t) i_ = 0;
  while (i_ + 1 < s_.size() && s_[i_ + 1].t_us - t0 <= t) ++i_;
  out.insertion_counts = ins_[i_];
  out.twist_counts = tw_[i_];
  out.inputs = s_[i_].inputs & (cathlab_rig_InputBit_INPUT_PEDAL_FLUORO | cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST);
  return more;
}

}  // namespace cathlab::rig
