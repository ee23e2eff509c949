#include "cathlab/session/adapt.hpp"

#include <algorithm>
#include <numbers>

namespace cathlab::session {

double blood_velocity_for(const std::string& n) {
  auto has = [&](const char* s) { return n.find(s) != std::string::npos; };
  if (has("ascending") || has("arch")) return 1.28;
  if (has("descending") || has("abdominal") || has("aorta")) return 1.17;
  if (has("carotid")) return has("right") ? 0.62 : 0.64;
  if (has("brachiocephalic")) return 0.9;
  if (has("subclavian")) return 0.62;
  if (has("iliac")) return 1.0;
  if (has("femoral")) return 0.9;
  return 0.5;
}

double mean_flow_for(const std::string& n) {
  auto has = [&](const char* s) { return n.find(s) != std::string::npos; };
  constexpr double kPerMin = 1e-3 / 60.0;  // L/min -> m^3/s
  constexpr double kCardiacOutput = 5.0 * kPerMin, kCca = 0.415 * kPerMin, kSubclavian = 0.25 * kPerMin;
  if (has("ascending") || has("arch")) return kCardiacOutput;
  if (has("descending") || has("abdominal") || has("thoracic_aorta")) return kCardiacOutput - 2.0 * (kCca + kSubclavian);
  if (has("common_carotid")) return kCca;
  return 0.0;
}

render::Anatomy to_anatomy(const vessel::Scene& scene, double spacing_m) {
  render::Anatomy a;
  const auto& tree = scene.tree;
  for (int i = 0; i < tree.size(); ++i) {
    const auto& v = tree.vessel(i);
    render::Vessel rv;
    rv.name = v.name;
    rv.parent = v.parent;
    rv.flow_toward_end = v.flow == vessel::Flow::along_s;
    rv.blood_velocity_m_s = blood_velocity_for(v.name);
    rv.mean_flow_m3_s = mean_flow_for(v.name);
    for (const auto& s : tree.sample(i, spacing_m)) {
      rv.centreline_m.push_back(lps_to_render(s.p_W));
      rv.radius_m.push_back(s.r_m);
    }
    a.vessels.push_back(std::move(rv));
  }
  render::validate(a);
  return a;
}

void to_pose(const nav::Engine& engine, render::CatheterPose& out) {
  const auto pos = engine.positions();
  const int first = engine.first_node();
  out.nodes_m.clear();
  for (int i = first; i < static_cast<int>(pos.size()); ++i) out.nodes_m.push_back(lps_to_render(pos[i]));
  out.tip = -1;
  out.outer_radius_m = engine.model().max_radius_m;
}

render::CArmPose carm_from_scene(const vessel::Scene& scene) {
  render::CArmPose c;
  constexpr double kDeg = std::numbers::pi / 180.0;
  c.lao_rad = scene.c_arm.lao_deg * kDeg;
  c.cranial_rad = scene.c_arm.cranial_deg * kDeg;
  c.sid_m = scene.c_arm.sid_m;
  c.sod_m = scene.c_arm.sod_m;
  c.field_m = std::clamp(scene.c_arm.detector_m, 0.1, 0.4);
  if (scene.c_arm.isocentre_W) c.isocentre_m = lps_to_render(*scene.c_arm.isocentre_W);
  return c;
}

}  // namespace cathlab::session
