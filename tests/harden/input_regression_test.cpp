// regressions of the fuzz findings (tests/fuzz), as plain tests in the normal suite; each
// crashing input is also kept in tests/fuzz/corpus/<target>/regress-* and replayed by the
// fuzz.<target>.corpus tests (which, in the sanitizer build, also catch the memory / UB ones).
#include <gtest/gtest.h>

#include <string>

#include "cathlab/rig/calibration_io.hpp"
#include "cathlab/rod/problem_io.hpp"
#include "cathlab/vessel/error.hpp"
#include "cathlab/vesselio/scene_json.hpp"
#include "cathlab/vesselio/vtp.hpp"

namespace {

using namespace cathlab;

// nlohmann throws out_of_range (not parse_error) for a number beyond double: 1e999 escaped
// the loaders' catch and terminated the program
TEST(FuzzRegression, CalibrationNumberBeyondDoubleIsAFileError) {
  const std::string text = R"({"format": "cathlab-rig-calibration", "version": 1,
    "insertion": {"mm_per_count": 1e999, "direction": 1}, "twist": {"rad_per_count": 0.001, "direction": 1}})";
  EXPECT_THROW(rig::parse_calibration(text, "cal.json"), rig::CalibrationFileError);
  try {
    rig::parse_calibration(text, "cal.json");
  } catch (const rig::CalibrationFileError& e) {
    EXPECT_NE(std::string(e.what()).find("cal.json"), std::string::npos) << e.what();
  }
}

TEST(FuzzRegression, RodProblemNumberBeyondDoubleIsAnError) {
  rod::Problem p;
  const std::string err = rod::parse_problem(R"({"elements": 7E447})", p);
  EXPECT_NE(err, "");
}

TEST(FuzzRegression, SceneNumberBeyondDoubleIsAnError) {
  EXPECT_THROW(vesselio::parse_scene_json(R"({"format": "cathlab-scene", "version": 1, "name": 1e999})", "/nonexistent",
                                          "s.json"),
               vessel::Error);
}

// a base64 (inline) array whose 4-byte header decodes to fewer bytes than the header: the
// reader copied 4 bytes out of a shorter string (ASan: stack-buffer-overflow)
TEST(FuzzRegression, VtpTruncatedBase64HeaderIsAnError) {
  const std::string vtp = R"(<?xml version="1.0"?>
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt32">
  <PolyData>
    <Piece NumberOfPoints="2" NumberOfLines="1">
      <PointData>
        <DataArray type="Float64" Name="MaximumInscribedSphereRadius" format="binary">AA</DataArray>
      </PointData>
      <Points>
        <DataArray type="Float64" Name="Points" NumberOfComponents="3" format="ascii">0 0 0 0 0 1</DataArray>
      </Points>
      <Lines>
        <DataArray type="Int64" Name="connectivity" format="ascii">0 1</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">2</DataArray>
      </Lines>
    </Piece>
  </PolyData>
</VTKFile>
)";
  EXPECT_THROW(vesselio::parse_vtp(vtp, "MaximumInscribedSphereRadius", "t.vtp"), vessel::Error);
}

// inf / NaN values (binary Float32 here; "nan" in ascii too) were imported as NaN geometry
TEST(FuzzRegression, VtpNonFiniteValuesAreAnError) {
  const std::string head = R"(<?xml version="1.0"?>
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">
  <PolyData>
    <Piece NumberOfPoints="2" NumberOfLines="1">
      <PointData>
        <DataArray type="Float64" Name="MaximumInscribedSphereRadius" format="ascii">0.5 0.5</DataArray>
      </PointData>
      <Points>
        <DataArray type="Float64" Name="Points" NumberOfComponents="3" format="ascii">)";
  const std::string tail = R"(</DataArray>
      </Points>
      <Lines>
        <DataArray type="Int64" Name="connectivity" format="ascii">0 1</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">2</DataArray>
      </Lines>
    </Piece>
  </PolyData>
</VTKFile>
)";
  EXPECT_NO_THROW(vesselio::parse_vtp(head + "0 0 0 0 0 1" + tail, "MaximumInscribedSphereRadius", "t.vtp"));
  EXPECT_THROW(vesselio::parse_vtp(head + "0 0 0 0 nan 1" + tail, "MaximumInscribedSphereRadius", "t.vtp"), vessel::Error);
  EXPECT_THROW(vesselio::parse_vtp(head + "0 0 inf 0 0 1" + tail, "MaximumInscribedSphereRadius", "t.vtp"), vessel::Error);
}

}  // namespace
