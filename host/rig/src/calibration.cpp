#include "cathlab/rig/calibration.hpp"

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

Calibration nominal_calibration(std::uint32_t insertion_counts_per_rev, std::uint32_t twist_counts_per_rev,
                                double wheel_diameter_mm) {
  Calibration c;
  const double ic = insertion_counts_per_rev > 0 ? insertion_counts_per_rev : 4096.0;
  const double tc = twist_counts_per_rev > 0 ? twist_counts_per_rev : 4096.0;
  c.insertion.scale = std::numbers::pi * wheel_diameter_mm / ic;
  c.twist.scale = 2.0 * std::numbers::pi / tc;
  c.note = "nominal";
  return c;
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
