#include "cathlab/rig/recording.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <random>

namespace cathlab::rig {
namespace {

std::vector<RigSample> synthetic(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<RigSample> out;
  Counts ins(2147480000);
  Counts tw(-5);
  for (std::size_t k = 0; k < n; ++k) {
    RigSample s;
    s.seq = static_cast<std::uint32_t>(k + (k > 500 ? 3 : 0));
    s.t_us = 1000 * s.seq;
    s.arrival_ns = 123456789 + static_cast<std::int64_t>(k) * 1000000 + static_cast<std::int64_t>(rng() % 5000);
    ins = count_add(ins, static_cast<std::int32_t>(rng() % 41) - 15);
    tw = count_add(tw, static_cast<std::int32_t>(rng() % 11) - 5);
    s.insertion = ins;
    s.twist = tw;
    s.inputs = static_cast<std::uint32_t>(rng() % 4);
    s.sample_period_us = 1000;
    s.epoch = k < 700 ? 1 : 2;
    s.lost_before = k == 501 ? 3 : 0;
    out.push_back(s);
  }
  return out;
}

TEST(Recording, WritesAndReadsBackEveryField) {
  const auto rec = synthetic(1000, 5);
  char dir[] = "/tmp/cathlab-rec-XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  const std::string path = std::string(dir) + "/r.txt";
  {
    RecordingWriter w(path);
    for (const auto& s : rec) w.write(s);
  }
  const auto back = read_recording(path);
  ASSERT_EQ(back.size(), rec.size());
  for (std::size_t k = 0; k < rec.size(); ++k) {
    EXPECT_EQ(back[k].arrival_ns, rec[k].arrival_ns - rec[0].arrival_ns);
    EXPECT_EQ(back[k].seq, rec[k].seq);
    EXPECT_EQ(back[k].t_us, rec[k].t_us);
    EXPECT_EQ(back[k].insertion, rec[k].insertion);
    EXPECT_EQ(back[k].twist, rec[k].twist);
    EXPECT_EQ(back[k].inputs, rec[k].inputs);
    EXPECT_EQ(back[k].epoch, rec[k].epoch);
    EXPECT_EQ(back[k].lost_before, rec[k].lost_before);
  }
  ::unlink(path.c_str());
  ::rmdir(dir);
}

TEST(Recording, ReplayIsBitForBitDeterministic) {
  const auto rec = synthetic(3000, 9);
  const Calibration cal = nominal_calibration(4096, 4096);
  const auto a = replay(rec, cal);
  const auto b = replay(rec, cal);
  ASSERT_EQ(a.size(), rec.size());
  EXPECT_EQ(trajectory_hash(a), trajectory_hash(b));
  // and the hash sees a one-count change anywhere
  auto rec2 = rec;
  rec2[1234].insertion = count_add(rec2[1234].insertion, 1);
  EXPECT_NE(trajectory_hash(replay(rec2, cal)), trajectory_hash(a));
  // the epoch change at 700 is held, not jumped
  EXPECT_EQ(a[700].insertion_mm, a[699].insertion_mm);
}

TEST(Recording, ParseErrorsNameLineAndColumn) {
  auto err = [](const std::string& text) {
    try {
      parse_recording(text, "r.txt");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string head = "cathlab-rig-recording 1\n# comment\n";
  EXPECT_NE(err("hello\n").find("r.txt:1: not a rig recording"), std::string::npos);
  EXPECT_NE(err("cathlab-rig-recording 9\n").find("version 9"), std::string::npos);
  EXPECT_NE(err(head + "0 1 1000 5 5 0 0 1000 1 0\n0 2 2000 5\n").find("r.txt:4: expected 10 columns, found 4"),
            std::string::npos);
  EXPECT_NE(err(head + "0 1 1000 5x 5 0 0 1000 1 0\n").find("r.txt:3: insertion_counts"), std::string::npos);
  EXPECT_NE(err(head + "0 -1 1000 5 5 0 0 1000 1 0\n").find("seq"), std::string::npos);
  EXPECT_NE(err("").find("empty"), std::string::npos);
}

}  // namespace
}  // namespace cathlab::rig
