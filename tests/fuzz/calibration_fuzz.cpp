// fuzz target "calibration": the rig's calibration file (JSON) -> Calibration. Bad input may
// only end in CalibrationFileError naming the field. A file that parses must survive its own
// writer: calibration_to_json, parsed back, gives the same JSON again.
#include <cstdint>
#include <string>

#include "cathlab/rig/calibration_io.hpp"
#include "fuzz_check.hpp"

using namespace cathlab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  rig::Calibration c;
  try {
    c = rig::parse_calibration(text, "fuzz");
  } catch (const rig::CalibrationFileError&) {
    return 0;
  }
  const std::string once = rig::calibration_to_json(c);
  const rig::Calibration back = rig::parse_calibration(once, "fuzz-again");
  FUZZ_CHECK(rig::calibration_to_json(back) == once);
  return 0;
}
