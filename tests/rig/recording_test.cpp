#include "cathlab/rig/recording.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <numbers>
#include <random>

#include "cathlab/rig/box.hpp"
#include "rig_test_util.hpp"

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
  const auto back = read_recording(path).samples;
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

TEST(Recording, AWellFormedRecordingHasNoDamage) {
  Recording rec;
  rec.samples = synthetic(1000, 3);  // with a recorded gap and an epoch change
  EXPECT_TRUE(check_recording(rec).empty());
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
  const std::string head = "cathlab-rig-recording 2\n# comment\n";
  EXPECT_NE(err("hello\n").find("r.txt:1: not a rig recording"), std::string::npos);
  EXPECT_NE(err("cathlab-rig-recording 9\n").find("version 9"), std::string::npos);
  EXPECT_NE(err(head + "0 1 1000 5 5 0 0 1000 1 0\n0 2 2000 5\n").find("r.txt:4: expected 10 columns, found 4"),
            std::string::npos);
  EXPECT_NE(err(head + "0 1 1000 5x 5 0 0 1000 1 0\n").find("r.txt:3: insertion_counts"), std::string::npos);
  EXPECT_NE(err(head + "0 -1 1000 5 5 0 0 1000 1 0\n").find("seq"), std::string::npos);
  EXPECT_NE(err("").find("empty"), std::string::npos);
  EXPECT_NE(err(head + "device uid=zz\n").find("r.txt:3: device uid"), std::string::npos);
}

const char* kV2Head =
    "cathlab-rig-recording 2\n"
    "device board_id=qemu-netduino2 firmware=0.1.0 protocol=1 uid=0badf00d insertion_counts_per_rev=2000 "
    "twist_counts_per_rev=4096 insertion_wheel_diameter_um=20000 twist_sleeve_teeth=40 twist_encoder_teeth=40 "
    "rate_hz=1000\n"
    "# host_ns seq t_us insertion_counts twist_counts inputs status sample_period_us epoch lost_before\n";

TEST(Recording, CarriesTheDeviceSoReplayUsesItsScale) {
  const wire::DeviceInfo info = test::qemu_like_info();
  char dir[] = "/tmp/cathlab-rec-XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  const std::string path = std::string(dir) + "/r.txt";
  {
    RecordingWriter w(path);
    w.device(info);
    w.device(info);  // the same box again: no second line
    RigSample s;
    s.epoch = 1;
    w.write(s);
    s.seq = 1;
    s.insertion = Counts(1996);
    w.write(s);
  }
  std::ifstream f(path);
  const std::string text((std::istreambuf_iterator<char>(f)), {});
  EXPECT_EQ(text.rfind(kV2Head, 0), 0u) << text;
  const Recording rec = read_recording(path);
  ASSERT_EQ(rec.devices.size(), 1u);
  EXPECT_STREQ(rec.devices[0].board_id, "qemu-netduino2");
  EXPECT_EQ(rec.devices[0].device_uid, 0x0badf00du);
  ASSERT_EQ(rec.samples.size(), 2u);
  EXPECT_EQ(rec.samples[1].device_uid, 0x0badf00du);
  const Calibration cal = recording_nominal(rec);
  EXPECT_NE(describe_calibration(cal).find("nominal from DeviceInfo of qemu-netduino2 uid 0badf00d"),
            std::string::npos);
  // replay's path: the file's box's scale, 1996 counts of a 2000-count 20 mm wheel
  EXPECT_NEAR(replay(rec.samples, cal).back().insertion_mm, 62.706, 5e-4);
  // and with no calibration chosen from the header, the tracker still follows the samples' box
  EXPECT_NEAR(replay(rec.samples, nominal_until_connected()).back().insertion_mm, 62.706, 5e-4);
  EXPECT_TRUE(check_recording(rec).empty());
  ::unlink(path.c_str());
  ::rmdir(dir);
}

TEST(Recording, ReadsVersion1AndSaysItUsesTheBoxDesign) {
  const Recording rec = parse_recording("cathlab-rig-recording 1\n# c\n0 0 0 0 0 0 0 1000 1 0\n0 1 1000 2400 0 0 0 1000 1 0\n");
  EXPECT_EQ(rec.version, 1);
  ASSERT_EQ(rec.samples.size(), 2u);
  EXPECT_EQ(rec.samples[0].device_uid, 0u);
  const Calibration cal = recording_nominal(rec);
  EXPECT_NE(describe_calibration(cal).find("the box design (a version 1 recording names no box)"), std::string::npos)
      << describe_calibration(cal);
  EXPECT_DOUBLE_EQ(cal.insertion.scale, std::numbers::pi * (box::kInsertionWheelDiameterUm / 1000.0) /
                                            box::kInsertionCountsPerRev);
}

TEST(Recording, ACutLastLineIsDroppedWithAWarningAndTheRestKept) {
  const std::string whole = std::string(kV2Head) + "0 0 0 0 0 0 0 1000 1 0\n1000000 1 1000 5 0 0 0 1000 1 0\n";
  for (const std::string cut : {"2000000 2 20", "2000000 2 2000 9 0 0 0 1000 1 0"}) {
    const Recording rec = parse_recording(whole + cut, "r.txt");
    EXPECT_TRUE(rec.truncated);
    ASSERT_EQ(rec.samples.size(), 2u);
    ASSERT_EQ(rec.warnings.size(), 1u);
    EXPECT_EQ(rec.warnings[0].line, 6);
    EXPECT_NE(rec.warnings[0].what.find("the 2 samples before it are kept"), std::string::npos) << rec.warnings[0].what;
  }
  EXPECT_FALSE(parse_recording(whole).truncated);
}

TEST(Recording, DamageIsFoundAndNamedByLine) {
  // lines 4.. are seq 0..9, 10 counts per frame
  std::vector<std::string> lines;
  for (int k = 0; k < 10; ++k) {
    lines.push_back(std::to_string(k * 1000000) + " " + std::to_string(k) + " " + std::to_string(k * 1000) + " " +
                    std::to_string(10 * k) + " 0 0 0 1000 1 0");
  }
  auto text = [&](const std::vector<std::string>& ls) {
    std::string t = kV2Head;
    for (const auto& l : ls) t += l + "\n";
    return t;
  };
  auto issues = [&](const std::vector<std::string>& ls) { return check_recording(parse_recording(text(ls), "r.txt")); };
  EXPECT_TRUE(issues(lines).empty());
  auto dup = lines;
  dup.insert(dup.begin() + 5, lines[4]);  // file line 9 repeats line 8
  auto d = issues(dup);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].line, 9);
  EXPECT_NE(d[0].what.find("duplicated line"), std::string::npos) << d[0].what;
  auto del = lines;
  del.erase(del.begin() + 5);  // seq 5 gone: line 9 is seq 6
  d = issues(del);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].line, 9);
  EXPECT_NE(d[0].what.find("1 line(s) missing"), std::string::npos) << d[0].what;
  auto swp = lines;
  std::swap(swp[5], swp[6]);
  d = issues(swp);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].line, 9);
  EXPECT_NE(d[0].what.find("lines 9 and 10 swapped"), std::string::npos) << d[0].what;
  auto jump = lines;
  jump[6] = "6000000 6 6000 90060 0 0 0 1000 1 0";  // line 10
  d = issues(jump);
  ASSERT_GE(d.size(), 1u);
  EXPECT_EQ(d[0].line, 10);
  EXPECT_NE(d[0].what.find("count jump: insertion 90010"), std::string::npos) << d[0].what;
  // a gap the link recorded (lost_before) and a new epoch are not damage
  auto ok = lines;
  ok[5] = "5000000 7 7000 70 0 0 0 1000 1 2";
  ok[6] = "6000000 0 0 900000 0 0 0 1000 2 0";
  ok.erase(ok.begin() + 7, ok.end());
  EXPECT_TRUE(issues(ok).empty());
}

}  // namespace
}  // namespace cathlab::rig
