// move scripts: commands, units, repeat/ramp expansion, errors with line numbers.
#include "cathlab/navio/script.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <stdexcept>

namespace cathlab::navio {
namespace {

TEST(Script, CommandsAndUnits) {
  const auto m = parse_script("push 2.5 mm\npull 1 cm  # back\ntwist 0.5 rad\ntwist -90 deg\nhold\n\n");
  ASSERT_EQ(m.size(), 5u);
  EXPECT_DOUBLE_EQ(m[0].push_m, 2.5e-3);
  EXPECT_DOUBLE_EQ(m[1].push_m, -1e-2);
  EXPECT_DOUBLE_EQ(m[2].twist_rad, 0.5);
  EXPECT_DOUBLE_EQ(m[3].twist_rad, -std::numbers::pi / 2);
  EXPECT_EQ(m[4].push_m, 0.0);
  EXPECT_EQ(m[3].line, 4);
}

TEST(Script, RepeatRampAndBlocks) {
  const auto m = parse_script("push 1 mm x 3\nramp twist 2 rad in 4\nrepeat 2\n  push 1 mm\n  repeat 2\n    twist 1 rad\n  end\nend\n");
  ASSERT_EQ(m.size(), 3u + 4u + 2u * 3u);
  EXPECT_DOUBLE_EQ(m[3].twist_rad, 0.5);
  EXPECT_DOUBLE_EQ(m[7].push_m, 1e-3);
  EXPECT_DOUBLE_EQ(m[8].twist_rad, 1.0);
  const auto r = parse_script("reset 40 mm 3.6 rad\n");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].kind, Move::Kind::reset);
  EXPECT_DOUBLE_EQ(r[0].push_m, 0.04);
  EXPECT_DOUBLE_EQ(r[0].twist_rad, 3.6);
}

void expect_error(const std::string& text, const std::string& needle) {
  try {
    parse_script(text, "s.txt");
    FAIL() << "no error for " << text;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Script, ErrorsNameTheLine) {
  expect_error("push 1 mm\nshove 2 mm\n", "s.txt:2: unknown command 'shove'");
  expect_error("push 1 furlong\n", "s.txt:1: length unit 'furlong'");
  expect_error("twist 1 mm\n", "angle unit 'mm'");
  expect_error("push mm\n", "needs a value");
  expect_error("push x mm\n", "'x' is not a number");
  expect_error("repeat 2\npush 1 mm\n", "s.txt:1: 'repeat' without 'end'");
  expect_error("end\n", "without 'repeat'");
  expect_error("push 1 mm x 0\n", "whole number");
  expect_error("ramp push 1 mm over 3\n", "ramp");
  expect_error("push 1 mm 2\n", "unexpected '2'");
}

}  // namespace
}  // namespace cathlab::navio
