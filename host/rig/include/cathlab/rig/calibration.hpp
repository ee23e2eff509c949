// calibration — encoder counts → physical units, and fitting it from marked passes.
//
// The box measures insertion with a friction wheel pressed on the catheter and twist with an
// encoder geared to the hub. Nominal scales follow from the geometry the box reports in its
// DeviceInfo (π·d_wheel / counts_per_rev; 2π / counts_per_rev · encoder_teeth / sleeve_teeth),
// but the wheel's effective diameter depends on the catheter (French size, coating, pressure),
// and a friction wheel slips. So the user calibrates:
//
//   insertion: pass a marked length L_i (e.g. 100 mm) through the wheel n times; pass i reads
//              c_i counts (signed).
//   twist:     turn the hub N_i full turns; pass i reads c_i counts, for 2π·N_i rad.
//
// Fit (same for both axes, with reference r_i = L_i or 2π·N_i, |r_i| > 0):
//   direction  d = sign(c_i / r_i), which must agree for every pass;
//   scale      k = Σ|r_i| / Σ|c_i|    [mm/count or rad/count]  (ratio estimator: the
//              maximum-likelihood scale when each pass's counts carry independent noise of
//              equal variance per unit length, and the plain mean for equal passes);
//   per pass   g_i = |c_i| / |r_i|    [counts per unit];
//   repeatability = std(g_i) / mean(g_i)        (sample std, relative);
//   slip       s = 1 − min(g_i) / max(g_i): a slipping wheel only ever loses counts, so the
//              best pass is the no-slip reference and the spread below it is slip.
// A wheel is flagged bad when slip or repeatability exceed their limits, directions disagree,
// a pass has too few counts to resolve the limit, or the scale is far off the nominal one.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cathlab/units.hpp"
#include "cathlab/wire/codec.hpp"

namespace cathlab::rig {

struct AxisCalibration {
  double scale{0.0};     // [mm/count] (insertion) or [rad/count] (twist), > 0
  int direction{1};      // +1 or -1: sign that makes insertion / clockwise-from-the-user positive
  double repeatability{0.0};  // relative std of counts per unit between passes (0 if not fitted)
  double slip{0.0};           // 1 - min/max counts per unit between passes (0 if not fitted)
  int passes{0};              // 0 = nominal, not fitted
  double value_per_count() const { return scale * direction; }
};

// kNominal follows the connected box: a RigTracker holding one takes the nominal scales of
// whichever box's samples it gets (RigSample carries them); kFile is fixed.
enum class CalibrationSource : std::uint8_t { kNominal, kFile };

struct Calibration {
  AxisCalibration insertion;  // scale in mm/count
  AxisCalibration twist;      // scale in rad/count
  std::uint32_t device_uid{0};  // 0 = not tied to a box
  std::string note;
  bool flagged_bad{false};      // calibrate judged the wheel or encoder bad (file field)
  CalibrationSource source{CalibrationSource::kNominal};
  // not in the file: where the scales came from ("DeviceInfo of <board> uid <hex>", the box
  // design, or the file's path), for describe_calibration() and the refusal messages
  std::string origin;
  std::string fallback;  // nominal: what the device did not report and the box design supplied
  bool force{false};     // not in the file: the user chose to use it despite calibration_problem()

  Millimetres insertion_mm(std::int64_t counts) const {
    return Millimetres(static_cast<double>(counts) * insertion.value_per_count());
  }
  Radians twist_rad(std::int64_t counts) const { return Radians(static_cast<double>(counts) * twist.value_per_count()); }
};

// the nominal scales of the box that sent `info`: insertion π·wheel_diameter / counts_per_rev,
// twist 2π / counts_per_rev · encoder_teeth / sleeve_teeth. A field the device reports as 0
// (firmware older than the mechanics fields) comes from the design of a box built from this
// repository (box.hpp), and `fallback` names it.
Calibration nominal_calibration(const wire::DeviceInfo& info);
// what a tool uses without a calibration file: the box design's nominal scales until the first
// sample names the connected box, whose scales a RigTracker then takes
Calibration nominal_until_connected();
// the same for a geometry given directly (tests, simulated boxes): a DeviceInfo with these
// fields, twist pulleys 1:1
Calibration nominal_calibration(std::uint32_t insertion_counts_per_rev, std::uint32_t twist_counts_per_rev,
                                double wheel_diameter_mm = 20.0);

// one line for every tool: "nominal from DeviceInfo of qemu-netduino2 uid 5100cafe: 0.031416
// mm/count, 0.001534 rad/count" or "cal.json (fitted on box uid 5100cafe, 5 + 3 passes): ..."
std::string describe_calibration(const Calibration& c);

// why a calibration must not be used on the box with uid `device_uid` (0 = not known yet): it
// was flagged bad by calibrate, or made on another box. Empty if fine or nominal. Names the
// file, both uids and the way to override (--force-calibration).
std::string calibration_problem(const Calibration& c, std::uint32_t device_uid);

// throws std::invalid_argument naming the field (scale <= 0 or not finite, direction not ±1, ...)
void validate(const Calibration& c);

struct CalibrationPass {
  std::int64_t counts{0};  // signed counts read over the pass
  double reference{0.0};   // signed true motion: mm for insertion, rad for twist
};

struct FitLimits {
  double max_slip{0.02};            // 2 %: spread of counts between passes
  double max_repeatability{0.01};   // 1 %: relative std between passes
  std::int64_t min_counts{200};     // per pass: 1 count must be ≤ 0.5 % of the pass
  int min_passes{3};
  double max_nominal_error{0.25};   // |k / k_nominal - 1|, if a nominal scale is given
};

struct AxisFit {
  bool ok{false};       // fitted (enough valid passes); may still be flagged bad
  bool bad{false};      // the wheel / encoder needs attention: see reasons
  std::vector<std::string> reasons;
  AxisCalibration cal;  // scale, direction, repeatability, slip, passes
  double mean_counts_per_unit{0.0};
  double residual_rms{0.0};  // rms of (k·|c_i| − |r_i|) [mm or rad]
};

// fits one axis; nominal_scale <= 0 skips the nominal check. Never throws; bad input (no passes,
// a zero reference, a non-finite value) comes back as ok=false with a reason naming the pass.
AxisFit fit_axis(const std::vector<CalibrationPass>& passes, const FitLimits& limits = {},
                 double nominal_scale = 0.0, const char* unit = "mm");

}  // namespace cathlab::rig
