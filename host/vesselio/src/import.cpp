// import — polylines in file units to vessel definitions in metres: unit conversion, optional
// arc-length resampling, dropping repeated points, and parents for the later cells.
#include "cathlab/vesselio/import.hpp"

#include <algorithm>
#include <cmath>

#include "cathlab/vessel/error.hpp"

namespace cathlab::vesselio {

namespace {

using vessel::Error;

// resample a polyline at arc-length spacing ds (ends kept); radii averaged over each interval
// so that the noisy inscribed-sphere radius is smoothed the same way the points are
void resample(std::vector<Eigen::Vector3d>& p, std::vector<double>& r, double ds) {
  std::vector<double> acc(p.size(), 0.0);
  for (size_t i = 1; i < p.size(); ++i) acc[i] = acc[i - 1] + (p[i] - p[i - 1]).norm();
  const double L = acc.back();
  const int n = std::max(1, static_cast<int>(std::round(L / ds)));
  std::vector<Eigen::Vector3d> np;
  std::vector<double> nr;
  size_t j = 0;
  for (int k = 0; k <= n; ++k) {
    const double l = L * k / n;
    while (j + 2 < p.size() && acc[j + 1] < l) ++j;
    const double seg = acc[j + 1] - acc[j];
    const double f = seg > 0 ? std::clamp((l - acc[j]) / seg, 0.0, 1.0) : 0.0;
    np.push_back(p[j] + f * (p[j + 1] - p[j]));
    // mean radius of the original points within half a spacing
    double sum = 0;
    int cnt = 0;
    for (size_t i = 0; i < p.size(); ++i)
      if (std::abs(acc[i] - l) <= 0.5 * L / n) sum += r[i], ++cnt;
    nr.push_back(cnt ? sum / cnt : r[j] + f * (r[j + 1] - r[j]));
  }
  p = std::move(np);
  r = std::move(nr);
}

// true if q lies inside the polyline tube of v (segments with linearly varying radius)
bool inside_polyline(const vessel::VesselDef& v, const Eigen::Vector3d& q) {
  for (size_t i = 0; i + 1 < v.points_m.size(); ++i) {
    const Eigen::Vector3d a = v.points_m[i], b = v.points_m[i + 1];
    const double l2 = (b - a).squaredNorm();
    const double t = l2 > 0 ? std::clamp((q - a).dot(b - a) / l2, 0.0, 1.0) : 0.0;
    const double r = v.radii_m[i] + t * (v.radii_m[i + 1] - v.radii_m[i]);
    if ((q - a - t * (b - a)).norm() < 0.9 * r) return true;
  }
  return false;
}

}  // namespace

std::vector<vessel::VesselDef> to_vessels(const VtpCentrelines& c, const ImportOptions& opt, const std::string& where) {
  if (!(opt.unit_m > 0.0) || !std::isfinite(opt.unit_m))
    throw Error(where + ".units: the file's length unit must be declared (VMR centrelines are in cm)");
  if (!(opt.resample_m >= 0.0) || !std::isfinite(opt.resample_m)) throw Error(where + ".resample: must be >= 0");
  std::vector<int> cells = opt.cells;
  if (cells.empty())
    for (int k = 0; k < static_cast<int>(c.lines.size()); ++k) cells.push_back(k);
  if (cells.empty()) throw Error(where + ": the file holds no line cells");
  std::vector<vessel::VesselDef> out;
  for (size_t n = 0; n < cells.size(); ++n) {
    const int k = cells[n];
    if (k < 0 || k >= static_cast<int>(c.lines.size()))
      throw Error(where + ".cells[" + std::to_string(n) + "]: no cell " + std::to_string(k) + " (file has " +
                  std::to_string(c.lines.size()) + ")");
    const Polyline& pl = c.lines[k];
    vessel::VesselDef v;
    v.name = cells.size() == 1 ? opt.name : opt.name + "_" + std::to_string(k);
    for (size_t i = 0; i < pl.points.size(); ++i) {
      const Eigen::Vector3d p = pl.points[i] * opt.unit_m;
      // repeated points (common in VMTK output) carry no direction
      if (!v.points_m.empty() && (p - v.points_m.back()).norm() < 1e-9) continue;
      v.points_m.push_back(p);
      v.radii_m.push_back(pl.radii[i] * opt.unit_m);
    }
    if (v.points_m.size() < 2)
      throw Error(where + ": cell " + std::to_string(k) + " has fewer than 2 distinct points");
    if (opt.resample_m > 0) resample(v.points_m, v.radii_m, opt.resample_m);
    if (n == 0) {
      v.parent = opt.parent;
    } else {
      for (const vessel::VesselDef& e : out)
        if (inside_polyline(e, v.points_m.front())) {
          v.parent = e.name;
          break;
        }
    }
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace cathlab::vesselio
