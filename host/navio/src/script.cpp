// script — move-script parser: tokens per line, blocks by a stack of (count, body).
#include "cathlab/navio/script.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace cathlab::navio {

namespace {

struct Ctx {
  const std::string& source;
  int line;
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(source + ":" + std::to_string(line) + ": " + what);
  }
};

double number(const Ctx& c, const std::string& tok) {
  char* end = nullptr;
  const double v = std::strtod(tok.c_str(), &end);
  if (tok.empty() || *end != '\0' || !std::isfinite(v)) c.fail("'" + tok + "' is not a number");
  return v;
}

int count(const Ctx& c, const std::string& tok) {
  const double v = number(c, tok);
  if (v < 1 || v > 1e6 || v != std::floor(v)) c.fail("count '" + tok + "' must be a whole number 1..1000000");
  return static_cast<int>(v);
}

double length_unit(const Ctx& c, const std::string& u) {
  if (u == "mm") return 1e-3;
  if (u == "cm") return 1e-2;
  if (u == "m") return 1.0;
  if (u == "um") return 1e-6;
  c.fail("length unit '" + u + "' unknown (mm, cm, m, um)");
}

double angle_unit(const Ctx& c, const std::string& u) {
  if (u == "rad") return 1.0;
  if (u == "deg") return 3.14159265358979323846 / 180.0;
  if (u == "turn") return 2.0 * 3.14159265358979323846;
  c.fail("angle unit '" + u + "' unknown (rad, deg, turn)");
}

// one motion command from tokens[i..]: push/pull/twist VALUE UNIT, or hold
Move motion(const Ctx& c, const std::vector<std::string>& t, size_t& i) {
  Move m;
  m.line = c.line;
  const std::string& verb = t[i++];
  if (verb == "hold") return m;
  if (verb != "push" && verb != "pull" && verb != "twist")
    c.fail("unknown command '" + verb + "' (push, pull, twist, hold, ramp, repeat, end, reset)");
  if (i + 1 >= t.size()) c.fail("'" + verb + "' needs a value and a unit");
  const double v = number(c, t[i]);
  const std::string& u = t[i + 1];
  i += 2;
  if (verb == "push") m.push_m = v * length_unit(c, u);
  else if (verb == "pull") m.push_m = -v * length_unit(c, u);
  else m.twist_rad = v * angle_unit(c, u);
  return m;
}

struct Block {
  int times;
  std::vector<Move> body;
  int line;
};

}  // namespace

std::vector<Move> parse_script(std::string_view text, const std::string& source) {
  std::vector<Block> stack;
  stack.push_back({1, {}, 0});
  std::istringstream in{std::string(text)};
  std::string raw;
  int ln = 0;
  while (std::getline(in, raw)) {
    ++ln;
    const Ctx c{source, ln};
    if (const size_t h = raw.find('#'); h != std::string::npos) raw.resize(h);
    std::istringstream ls(raw);
    std::vector<std::string> t;
    for (std::string w; ls >> w;) t.push_back(w);
    if (t.empty()) continue;
    std::vector<Move>& out = stack.back().body;
    if (t[0] == "repeat") {
      if (t.size() != 2) c.fail("'repeat N' takes one count");
      stack.push_back({count(c, t[1]), {}, ln});
      continue;
    }
    if (t[0] == "end") {
      if (t.size() != 1) c.fail("'end' takes nothing");
      if (stack.size() == 1) c.fail("'end' without 'repeat'");
      Block b = std::move(stack.back());
      stack.pop_back();
      for (int k = 0; k < b.times; ++k) stack.back().body.insert(stack.back().body.end(), b.body.begin(), b.body.end());
      continue;
    }
    if (t[0] == "reset") {
      if (t.size() != 3 && t.size() != 5) c.fail("'reset LENGTH UNIT [ANGLE UNIT]'");
      Move m;
      m.kind = Move::Kind::reset;
      m.line = ln;
      m.push_m = number(c, t[1]) * length_unit(c, t[2]);
      if (m.push_m < 0) c.fail("reset length must be >= 0");
      if (t.size() == 5) m.twist_rad = number(c, t[3]) * angle_unit(c, t[4]);
      out.push_back(m);
      continue;
    }
    if (t[0] == "ramp") {
      // ramp VERB VALUE UNIT in N
      if (t.size() != 6 || t[4] != "in") c.fail("'ramp push|pull|twist VALUE UNIT in N'");
      size_t i = 1;
      Move m = motion(c, t, i);
      const int n = count(c, t[5]);
      m.push_m /= n;
      m.twist_rad /= n;
      for (int k = 0; k < n; ++k) out.push_back(m);
      continue;
    }
    size_t i = 0;
    Move m = motion(c, t, i);
    int times = 1;
    if (i < t.size()) {
      if (t[i] != "x" || i + 2 != t.size()) c.fail("unexpected '" + t[i] + "' (a command may end with 'x N')");
      times = count(c, t[i + 1]);
    }
    for (int k = 0; k < times; ++k) out.push_back(m);
  }
  if (stack.size() != 1) {
    const Ctx c{source, stack.back().line};
    c.fail("'repeat' without 'end'");
  }
  return std::move(stack.front().body);
}

}  // namespace cathlab::navio
