#include "cathlab/rig/calibration_io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

namespace cathlab::rig {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_calibration(text, "cal.json");
  } catch (const CalibrationFileError& e) {
    return e.what();
  }
  return "";
}

const char* kGood = R"({
  "format": "cathlab-rig-calibration", "version": 1, "device_uid": 1234, "note": "bench A",
  "insertion": {"mm_per_count": 0.0153, "direction": -1, "repeatability": 0.002, "slip": 0.004, "passes": 5},
  "twist": {"rad_per_count": 0.00153, "direction": 1}
})";

TEST(CalibrationFile, ParsesAllFields) {
  const Calibration c = parse_calibration(kGood);
  EXPECT_EQ(c.insertion.scale, 0.0153);
  EXPECT_EQ(c.insertion.direction, -1);
  EXPECT_EQ(c.insertion.repeatability, 0.002);
  EXPECT_EQ(c.insertion.slip, 0.004);
  EXPECT_EQ(c.insertion.passes, 5);
  EXPECT_EQ(c.twist.scale, 0.00153);
  EXPECT_EQ(c.twist.passes, 0);
  EXPECT_EQ(c.device_uid, 1234u);
  EXPECT_EQ(c.note, "bench A");
  EXPECT_FALSE(c.flagged_bad);  // optional: a file written before the field is not flagged
  EXPECT_EQ(c.source, CalibrationSource::kFile);
  EXPECT_EQ(c.origin, "calibration");
}

TEST(CalibrationFile, KeepsTheFlagAndRejectsANonBoolean) {
  Calibration c = nominal_calibration(4096, 4096);
  c.flagged_bad = true;
  const Calibration back = parse_calibration(calibration_to_json(c), "cal.json");
  EXPECT_TRUE(back.flagged_bad);
  EXPECT_EQ(back.origin, "cal.json");
  std::string text = kGood;
  text.insert(text.find("\"note\""), "\"flagged_bad\": 1, ");
  EXPECT_NE(error_of(text).find("flagged_bad: must be true or false"), std::string::npos) << error_of(text);
}

TEST(CalibrationFile, RoundTripsExactly) {
  Calibration c = nominal_calibration(4096, 2000);
  c.insertion.scale = 0.1 + 0.2;  // a double with a long expansion
  c.insertion.direction = -1;
  c.twist.slip = 1.0 / 3.0;
  c.device_uid = 0xFFFFFFFFu;
  char dir[] = "/tmp/cathlab-cal-XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  const std::string path = std::string(dir) + "/cal.json";
  save_calibration(path, c);
  const Calibration d = load_calibration(path);
  EXPECT_EQ(d.insertion.scale, c.insertion.scale);
  EXPECT_EQ(d.insertion.direction, -1);
  EXPECT_EQ(d.twist.scale, c.twist.scale);
  EXPECT_EQ(d.twist.slip, c.twist.slip);
  EXPECT_EQ(d.device_uid, c.device_uid);
  ::unlink(path.c_str());
  ::rmdir(dir);
}

TEST(CalibrationFile, ErrorsNameTheField) {
  EXPECT_NE(error_of(R"({"format": "cathlab-rig-calibration", "version": 1, "twist": {"rad_per_count": 1, "direction": 1}})")
                .find("cal.json: insertion: missing"),
            std::string::npos);
  std::string t = kGood;
  EXPECT_NE(error_of(std::string(t).replace(t.find("0.0153,"), 6, "\"big\"")).find("insertion.mm_per_count: must be a number"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(t).replace(t.find("0.0153,"), 6, "-0.01")).find("insertion.mm_per_count: must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(t).replace(t.find("\"direction\": -1"), 15, "\"direction\": 2")).find("insertion.direction"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(t).replace(t.find("0.004"), 5, "1.5")).find("insertion.slip"), std::string::npos);
  EXPECT_NE(error_of(std::string(t).replace(t.find("\"version\": 1"), 12, "\"version\": 7")).find("version: is 7"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(t).replace(t.find("cathlab-rig-calibration"), 7, "foo")).find("format"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(t).replace(t.find("1234"), 4, "-5")).find("device_uid"), std::string::npos);
  const std::string bad_json = error_of("{\n  \"format\": \n}");
  EXPECT_NE(bad_json.find("not valid JSON"), std::string::npos);
  EXPECT_NE(bad_json.find("line 3"), std::string::npos) << bad_json;
  EXPECT_NE(error_of("[1, 2]").find("top level"), std::string::npos);
}

TEST(CalibrationFile, MissingFileSaysSo) {
  try {
    load_calibration("/nonexistent/cal.json");
    FAIL();
  } catch (const CalibrationFileError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/cal.json: cannot open"), std::string::npos);
  }
}

TEST(CalibrationFile, RefusesToWriteAnInvalidCalibration) {
  Calibration c = nominal_calibration(4096, 4096);
  c.insertion.direction = 0;
  EXPECT_THROW(calibration_to_json(c), std::invalid_argument);
}

}  // namespace
}  // namespace cathlab::rig
