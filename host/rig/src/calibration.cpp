#include "cathlab/rig/calibration.hpp"

#include "cathlab/rig/box.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace cathlab::rig {
namespace {

std::string fmt(const char* f, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

void validate_axis(const AxisCalibration& a, const char* name) {
  const std::string n = std::string("calibration.") + name;
  if (!std::isfinite(a.scale) || a.scale <= 0.0) throw std::invalid_argument(n + ".scale: must be finite and > 0");
  if (a.direction != 1 && a.direction != -1) throw std::invalid_argument(n + ".direction: must be +1 or -1");
  if (!std::isfinite(a.repeatability) || a.repeatability < 0.0)
    throw std::invalid_argument(n + ".repeatability: must be finite and >= 0");
  if (!std::isfinite(a.slip) || a.slip < 0.0 || a.slip > 1.0)
    throw std::invalid_argument(n + ".slip: must be in [0, 1]");
  if (a.passes < 0) throw std::invalid_argument(n + ".passes: must be >= 0");
}

}  // namespace

Calibration nominal_calibration(const wire::DeviceInfo& info) {
  Calibration c;
  std::string fallback;
  const auto take = [&fallback](std::uint32_t reported, std::uint32_t design, const char* what) {
    if (reported != 0) return reported;
    fallback += (fallback.empty() ? "" : ", ") + std::string(what);
    return design;
  };
  const double ins_cpr = take(info.insertion_counts_per_rev, box::kInsertionCountsPerRev, "insertion counts per rev");
  const double tw_cpr = take(info.twist_counts_per_rev, box::kTwistCountsPerRev, "twist counts per rev");
  const double wheel_um = take(info.insertion_wheel_diameter_um, box::kInsertionWheelDiameterUm, "wheel diameter");
  // the pulleys are one fact: a device reports both or neither
  const bool pulleys = info.twist_sleeve_teeth != 0 && info.twist_encoder_teeth != 0;
  if (!pulleys) fallback += (fallback.empty() ? "" : ", ") + std::string("twist pulleys");
  const double sleeve = pulleys ? info.twist_sleeve_teeth : box::kTwistSleeveTeeth;
  const double encoder = pulleys ? info.twist_encoder_teeth : box::kTwistEncoderTeeth;
  c.insertion.scale = std::numbers::pi * (wheel_um / 1000.0) / ins_cpr;
  // one encoder revolution is encoder/sleeve hub turns (ratio first: 1:1 pulleys leave 2π/cpr exact)
  c.twist.scale = 2.0 * std::numbers::pi / tw_cpr * (encoder / sleeve);
  c.device_uid = info.device_uid;
  c.source = CalibrationSource::kNominal;
  c.note = "nominal";
  char buf[96];
  if (info.board_id[0] == '\0' && info.device_uid == 0) {
    c.origin = "the box design (no DeviceInfo)";
  } else {
    std::snprintf(buf, sizeof buf, "DeviceInfo of %s uid %08x", info.board_id[0] != '\0' ? info.board_id : "?",
                  info.device_uid);
    c.origin = buf;
  }
  c.fallback = fallback;
  return c;
}

Calibration nominal_until_connected() {
  Calibration c = nominal_calibration(wire::DeviceInfo{});
  c.origin = "the box design until a box reports its DeviceInfo";
  c.fallback.clear();
  return c;
}

Calibration nominal_calibration(std::uint32_t insertion_counts_per_rev, std::uint32_t twist_counts_per_rev,
                                double wheel_diameter_mm) {
  wire::DeviceInfo info = cathlab_rig_DeviceInfo_init_zero;
  info.insertion_counts_per_rev = insertion_counts_per_rev;
  info.twist_counts_per_rev = twist_counts_per_rev;
  info.insertion_wheel_diameter_um = static_cast<std::uint32_t>(std::llround(wheel_diameter_mm * 1000.0));
  info.twist_sleeve_teeth = 1;
  info.twist_encoder_teeth = 1;
  Calibration c = nominal_calibration(info);
  c.origin = "the given geometry";
  return c;
}

std::string describe_calibration(const Calibration& c) {
  char scales[96];
  std::snprintf(scales, sizeof scales, "%.6f mm/count, %.6f rad/count", c.insertion.value_per_count(),
                c.twist.value_per_count());
  if (c.source == CalibrationSource::kNominal) {
    std::string s = "nominal from " + c.origin + ": " + scales;
    if (!c.fallback.empty()) s += " (" + c.fallback + " not reported by the device: from the box design)";
    return s;
  }
  char fitted[96];
  std::snprintf(fitted, sizeof fitted, "fitted on box uid %08x, %d + %d passes", c.device_uid, c.insertion.passes,
                c.twist.passes);
  std::string s = c.origin + " (" + (c.device_uid != 0 || c.insertion.passes > 0 ? fitted : "not tied to a box") +
                  "): " + scales;
  if (c.flagged_bad) s += "; FLAGGED BAD by calibrate";
  if (c.force) s += "; used by --force-calibration";
  return s;
}

std::string calibration_problem(const Calibration& c, std::uint32_t device_uid) {
  if (c.source != CalibrationSource::kFile) return "";
  std::string p;
  if (c.flagged_bad) p = "calibration " + c.origin + " was flagged bad by calibrate (the wheel or encoder needs attention)";
  if (device_uid != 0 && c.device_uid != 0 && c.device_uid != device_uid) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "was made on box uid %08x, the connected box is uid %08x", c.device_uid, device_uid);
    p += (p.empty() ? "calibration " + c.origin + " " : "; it ") + buf;
  }
  if (!p.empty()) p += ": recalibrate (cathlab rig calibrate), or pass --force-calibration to use it anyway";
  return p;
}

void validate(const Calibration& c) {
  validate_axis(c.insertion, "insertion");
  validate_axis(c.twist, "twist");
}

AxisFit fit_axis(const std::vector<CalibrationPass>& passes, const FitLimits& lim, double nominal_scale,
                 const char* unit) {
  AxisFit fit;
  if (passes.empty()) {
    fit.reasons.push_back("no passes");
    return fit;
  }
  int pos = 0;
  int neg = 0;
  for (std::size_t i = 0; i < passes.size(); ++i) {
    const auto& p = passes[i];
    const std::string name = "pass " + std::to_string(i + 1);
    if (!std::isfinite(p.reference) || p.reference == 0.0) {
      fit.reasons.push_back(name + ": reference motion must be finite and non-zero");
      return fit;
    }
    if (p.counts == 0) {
      fit.reasons.push_back(name + ": no counts (encoder not connected, or the wheel did not turn)");
      return fit;
    }
    ((p.counts > 0) == (p.reference > 0) ? pos : neg) += 1;
  }
  fit.ok = true;
  fit.cal.passes = static_cast<int>(passes.size());
  fit.cal.direction = pos >= neg ? 1 : -1;
  if (pos != 0 && neg != 0) {
    fit.bad = true;
    fit.reasons.push_back("direction disagrees between passes (" + std::to_string(pos) + " one way, " +
                          std::to_string(neg) + " the other): loose wheel or a pass done backwards");
  }
  if (static_cast<int>(passes.size()) < lim.min_passes) {
    fit.bad = true;
    fit.reasons.push_back("only " + std::to_string(passes.size()) + " passes; need " + std::to_string(lim.min_passes) +
                          " to judge repeatability and slip");
  }

  double sum_ref = 0.0;
  double sum_counts = 0.0;
  std::vector<double> g;
  g.reserve(passes.size());
  for (std::size_t i = 0; i < passes.size(); ++i) {
    const double c = std::fabs(static_cast<double>(passes[i].counts));
    const double r = std::fabs(passes[i].reference);
    sum_ref += r;
    sum_counts += c;
    g.push_back(c / r);
    if (std::llabs(passes[i].counts) < lim.min_counts) {
      fit.bad = true;
      fit.reasons.push_back("pass " + std::to_string(i + 1) + ": only " + std::to_string(std::llabs(passes[i].counts)) +
                            " counts; need " + std::to_string(lim.min_counts) + " (longer pass or finer encoder)");
    }
  }
  const double k = sum_ref / sum_counts;
  fit.cal.scale = k;

  double mean = 0.0;
  for (const double v : g) mean += v;
  mean /= static_cast<double>(g.size());
  double var = 0.0;
  for (const double v : g) var += (v - mean) * (v - mean);
  var = g.size() > 1 ? var / static_cast<double>(g.size() - 1) : 0.0;
  fit.mean_counts_per_unit = mean;
  fit.cal.repeatability = std::sqrt(var) / mean;
  const auto [gmin, gmax] = std::minmax_element(g.begin(), g.end());
  fit.cal.slip = 1.0 - *gmin / *gmax;

  double rss = 0.0;
  for (const auto& p : passes) {
    const double e = k * std::fabs(static_cast<double>(p.counts)) - std::fabs(p.reference);
    rss += e * e;
  }
  fit.residual_rms = std::sqrt(rss / static_cast<double>(passes.size()));

  if (fit.cal.slip > lim.max_slip) {
    fit.bad = true;
    fit.reasons.push_back(fmt("slip %.2f %% between passes exceeds %.2f %%: wheel slipping (pressure, worn tyre)",
                              100.0 * fit.cal.slip, 100.0 * lim.max_slip));
  }
  if (fit.cal.repeatability > lim.max_repeatability) {
    fit.bad = true;
    fit.reasons.push_back(fmt("repeatability %.2f %% exceeds %.2f %%: inconsistent passes or a noisy encoder",
                              100.0 * fit.cal.repeatability, 100.0 * lim.max_repeatability));
  }
  if (nominal_scale > 0.0 && std::fabs(k / nominal_scale - 1.0) > lim.max_nominal_error) {
    fit.bad = true;
    fit.reasons.push_back(fmt("scale is %.1f %% off the nominal one (", 100.0 * (k / nominal_scale - 1.0)) +
                          fmt("%.6g ", nominal_scale) + unit +
                          "/count): wrong wheel, wrong counts per rev, or a pass of the wrong length");
  }
  return fit;
}

}  // namespace cathlab::rig
