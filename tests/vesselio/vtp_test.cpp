// vtp tests: round trips through an independent writer in every encoding, unit handling on
// import, and clear errors for malformed files.
#include "cathlab/vesselio/vtp.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cathlab/vessel/error.hpp"
#include "cathlab/vessel/tree.hpp"
#include "cathlab/vesselio/import.hpp"
#include "vtp_writer.hpp"

namespace cathlab::vesselio {
namespace {

using testing::Encoding;
using testing::Line;
using testing::WriterOptions;

// a small tree in cm (VMR convention): a trunk and two branches starting inside it
std::vector<Line> small_tree_cm() {
  std::vector<Line> out(3);
  for (int i = 0; i < 30; ++i) {
    const double t = i / 29.0;
    out[0].p.emplace_back(0.1 * std::sin(3.14159265358979 * t), 0.05 * t, 6.0 * t);
    out[0].r.push_back(0.8 - 0.2 * t);
  }
  for (int b = 1; b <= 2; ++b) {
    const double side = b == 1 ? -1 : 1;
    for (int i = 0; i < 20; ++i) {
      const double t = i / 19.0;
      out[b].p.emplace_back(side * 4.0 * t * t + side * 0.5 * t, 0.05 + 0.02 * t, 6.0 + 4.0 * t);
      out[b].r.push_back(0.45 - 0.1 * t);
    }
    // start on the trunk's last point, as VMTK branch-split centrelines touch
    out[b].p[0] = out[0].p.back();
  }
  return out;
}

void expect_same(const VtpCentrelines& got, const std::vector<Line>& want, double tol) {
  ASSERT_EQ(got.lines.size(), want.size());
  for (size_t k = 0; k < want.size(); ++k) {
    ASSERT_EQ(got.lines[k].points.size(), want[k].p.size());
    for (size_t i = 0; i < want[k].p.size(); ++i) {
      EXPECT_LE((got.lines[k].points[i] - want[k].p[i]).norm(), tol * want[k].p[i].norm() + 1e-300);
      EXPECT_LE(std::abs(got.lines[k].radii[i] - want[k].r[i]), tol * want[k].r[i]);
    }
  }
}

TEST(Vtp, RoundTripEveryEncoding) {
  const auto tree = small_tree_cm();
  struct Case {
    const char* what;
    WriterOptions o;
    double tol;
  };
  std::vector<Case> cases;
  auto add = [&](const char* what, Encoding e, bool z, bool h64, bool f32, bool sep) {
    WriterOptions o;
    o.encoding = e;
    o.compress = z;
    o.header64 = h64;
    o.float32 = f32;
    o.separate_header = sep;
    // ascii text carries 17 digits: exact; Float32 rounds to 2^-24 relative
    cases.push_back({what, o, f32 ? 6e-8 : (e == Encoding::ascii ? 1e-16 : 0.0)});
  };
  add("ascii", Encoding::ascii, false, false, false, true);
  add("inline base64, joint header", Encoding::inline_base64, false, false, false, false);
  add("inline base64, separate header", Encoding::inline_base64, false, true, false, true);
  add("inline base64 zlib", Encoding::inline_base64, true, false, true, true);
  add("appended base64 zlib UInt64", Encoding::appended_base64, true, true, false, true);
  add("appended base64 zlib UInt32 Float32", Encoding::appended_base64, true, false, true, true);
  add("appended base64 uncompressed", Encoding::appended_base64, false, true, false, false);
  add("appended raw", Encoding::appended_raw, false, false, false, true);
  add("appended raw zlib UInt64", Encoding::appended_raw, true, true, true, true);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string file = testing::write_vtp(tree, c.o);
    const VtpCentrelines got = parse_vtp(file);
    expect_same(got, tree, c.tol);
    EXPECT_EQ(got.point_arrays, std::vector<std::string>{"MaximumInscribedSphereRadius"});
  }
}

TEST(Vtp, ImportConvertsDeclaredUnitsAndBuildsATree) {
  const auto tree = small_tree_cm();
  WriterOptions o;
  o.encoding = Encoding::appended_base64;
  o.compress = true;
  const VtpCentrelines c = parse_vtp(testing::write_vtp(tree, o));
  ImportOptions opt;
  opt.unit_m = 0.01;  // cm
  opt.name = "vmr";
  const auto defs = to_vessels(c, opt);
  ASSERT_EQ(defs.size(), 3u);
  EXPECT_EQ(defs[0].name, "vmr_0");
  EXPECT_EQ(defs[1].parent, "vmr_0");
  EXPECT_EQ(defs[2].parent, "vmr_0");
  EXPECT_NEAR(defs[0].points_m.back().z(), 0.06, 1e-15);
  EXPECT_NEAR(defs[0].radii_m.front(), 0.008, 1e-15);
  vessel::TreeDef td;
  td.vessels = defs;
  const vessel::Tree t = vessel::Tree::build(td);
  EXPECT_EQ(t.size(), 3);
  EXPECT_NEAR(t.vessel(0).length_m, 0.06, 0.002);
  // resampled at 5 mm: about 60 / 5 + 1 points on the trunk
  opt.resample_m = 0.005;
  const auto coarse = to_vessels(c, opt);
  EXPECT_EQ(coarse[0].points_m.size(), 13u);
  EXPECT_NEAR(coarse[0].points_m.back().z(), 0.06, 1e-12);
  // units must be declared
  opt.unit_m = 0;
  EXPECT_THROW((void)to_vessels(c, opt), vessel::Error);
}

std::string error_of(const std::string& file, const std::string& radius = "MaximumInscribedSphereRadius") {
  try {
    (void)parse_vtp(file, radius, "bad.vtp");
  } catch (const vessel::Error& e) {
    return e.what();
  }
  return "";
}

TEST(Vtp, MalformedFilesGiveClearErrors) {
  const auto tree = small_tree_cm();
  WriterOptions o;
  o.encoding = Encoding::appended_base64;
  o.compress = true;
  const std::string good = testing::write_vtp(tree, o);

  // truncated XML: expat's message with line and column
  std::string e = error_of(good.substr(0, good.size() / 3));
  EXPECT_NE(e.find("bad.vtp:"), std::string::npos) << e;
  EXPECT_NE(e.find("XML error"), std::string::npos) << e;

  // missing radius array: named, with what was found
  e = error_of(good, "Radius");
  EXPECT_NE(e.find("no array named 'Radius' (found: MaximumInscribedSphereRadius)"), std::string::npos) << e;

  // corrupt zlib stream: flip bytes in the middle of the appended data
  std::string bad = good;
  const size_t at = bad.find('_', bad.find("<AppendedData")) + 200;
  for (size_t i = at; i < at + 24; ++i) bad[i] = bad[i] == 'A' ? 'B' : 'A';
  e = error_of(bad);
  EXPECT_FALSE(e.empty());
  EXPECT_NE(e.find("DataArray"), std::string::npos) << e;

  // invalid base64 character
  bad = good;
  bad[bad.find('_', bad.find("<AppendedData")) + 3] = '*';
  EXPECT_NE(error_of(bad).find("invalid base64"), std::string::npos) << error_of(bad);

  // connectivity pointing past the points (ascii file edited)
  WriterOptions a;
  const std::string ascii = testing::write_vtp(tree, a);
  bad = ascii;
  const size_t c = bad.find("Name=\"connectivity\"");
  const size_t nl = bad.find('\n', c);
  bad.insert(nl + 1, "          99999 ");
  e = error_of(bad);
  EXPECT_TRUE(e.find("connectivity") != std::string::npos || e.find("offsets") != std::string::npos) << e;

  // not PolyData
  bad = ascii;
  bad.replace(bad.find("type=\"PolyData\""), 15, "type=\"ImageData\"");
  EXPECT_NE(error_of(bad).find("expected PolyData"), std::string::npos);

  // a non-number in ascii data
  bad = ascii;
  bad.insert(bad.find('\n', bad.find("Name=\"Points\"")) + 1, " abc ");
  EXPECT_NE(error_of(bad).find("'abc"), std::string::npos) << error_of(bad);

  // missing file
  EXPECT_THROW((void)read_vtp("/nonexistent/x.vtp"), vessel::Error);
}

TEST(Vtp, MutatedFilesNeverCrash) {
  // random byte edits and truncations of valid files: each parse either succeeds or throws
  // vessel::Error; nothing else escapes (run under CATHLAB_SANITIZE for memory errors)
  const auto tree = small_tree_cm();
  std::mt19937 rng(77);
  int errors = 0, parsed = 0;
  for (Encoding enc : {Encoding::ascii, Encoding::inline_base64, Encoding::appended_base64, Encoding::appended_raw}) {
    for (bool z : {false, true}) {
      WriterOptions o;
      o.encoding = enc;
      o.compress = z;
      const std::string good = testing::write_vtp(tree, o);
      for (int trial = 0; trial < 150; ++trial) {
        std::string bad = good;
        const int edits = 1 + static_cast<int>(rng() % 4);
        for (int e = 0; e < edits; ++e) bad[rng() % bad.size()] = static_cast<char>(rng() & 0xff);
        if (trial % 5 == 0) bad.resize(rng() % bad.size());
        try {
          (void)parse_vtp(bad);
          ++parsed;
        } catch (const vessel::Error&) {
          ++errors;
        }
      }
    }
  }
  EXPECT_GT(errors, 300);
  EXPECT_EQ(errors + parsed, 8 * 150);
}

}  // namespace
}  // namespace cathlab::vesselio
