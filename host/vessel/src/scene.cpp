// scene — validation of the access point and display defaults, and the build.
#include "cathlab/vessel/scene.hpp"

#include <cmath>
#include <cstdio>

#include "cathlab/vessel/error.hpp"

namespace cathlab::vessel {

namespace {
std::string mm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f mm", m * 1e3);
  return buf;
}
}  // namespace

Scene build_scene(const SceneDef& def) {
  Scene sc;
  sc.name = def.name;
  sc.description = def.description;
  sc.tree = Tree::build(def.tree, &sc.warnings);

  if (!def.access_p_W.allFinite()) throw Error("access.position: not a finite point");
  if (!def.access_dir_W.allFinite() || def.access_dir_W.norm() < 1e-12)
    throw Error("access.direction: must be a finite non-zero direction");
  const WallQuery q = sc.tree.query(def.access_p_W, 0.0);
  if (!q.inside)
    throw Error("access.position: lies " + mm(q.d_m) + " outside every vessel (nearest '" +
                sc.tree.vessel(q.vessel).name + "')");
  sc.access.p_W = def.access_p_W;
  sc.access.dir_W = def.access_dir_W.normalized();
  sc.access.vessel = q.vessel;
  sc.access.s_m = q.s_m;
  const Eigen::Vector3d t = sc.tree.vessel(q.vessel).line.eval(q.s_m).dc.normalized();
  if (std::abs(t.dot(sc.access.dir_W)) < 0.5)
    sc.warnings.push_back("access.direction: more than 60 degrees off the axis of '" + sc.tree.vessel(q.vessel).name +
                          "'");

  if (def.catheter_length_m && !(*def.catheter_length_m > 0.0 && std::isfinite(*def.catheter_length_m)))
    throw Error("catheter_length: must be finite and > 0");
  sc.catheter_length_m = def.catheter_length_m;

  const CArm& c = def.c_arm;
  if (!(std::abs(c.lao_deg) <= 180.0)) throw Error("c_arm.lao_deg: must lie in [-180, 180]");
  if (!(std::abs(c.cranial_deg) <= 90.0)) throw Error("c_arm.cranial_deg: must lie in [-90, 90]");
  if (!(c.sid_m > 0.0 && std::isfinite(c.sid_m))) throw Error("c_arm.sid: must be finite and > 0");
  if (!(c.sod_m > 0.0 && c.sod_m < c.sid_m)) throw Error("c_arm.sod: must lie in (0, sid)");
  if (!(c.detector_m > 0.0 && std::isfinite(c.detector_m))) throw Error("c_arm.detector: must be finite and > 0");
  if (c.isocentre_W && !c.isocentre_W->allFinite()) throw Error("c_arm.isocentre: not a finite point");
  sc.c_arm = c;
  if (!sc.c_arm.isocentre_W) sc.c_arm.isocentre_W = 0.5 * (sc.tree.bounds_min() + sc.tree.bounds_max());

  const Display& d = def.display;
  if (d.width_px < 16 || d.width_px > 8192) throw Error("display.width_px: must lie in [16, 8192]");
  if (d.height_px < 16 || d.height_px > 8192) throw Error("display.height_px: must lie in [16, 8192]");
  if (!(d.frame_rate_hz > 0.0 && d.frame_rate_hz <= 120.0)) throw Error("display.frame_rate_hz: must lie in (0, 120]");
  sc.display = d;
  return sc;
}

}  // namespace cathlab::vessel
