// calibration_io — the calibration file (JSON), see docs/rig.md for the format.
#pragma once

#include <stdexcept>
#include <string>

#include "cathlab/rig/calibration.hpp"

namespace cathlab::rig {

class CalibrationFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

constexpr const char* kCalibrationFormat = "cathlab-rig-calibration";
constexpr int kCalibrationVersion = 1;

// throw CalibrationFileError naming the file and the field
Calibration parse_calibration(const std::string& json_text, const std::string& origin = "calibration");
Calibration load_calibration(const std::string& path);
std::string calibration_to_json(const Calibration& c);
// writes atomically (temporary file + rename)
void save_calibration(const std::string& path, const Calibration& c);

}  // namespace cathlab::rig
