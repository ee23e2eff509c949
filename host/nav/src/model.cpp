// model — discretisation of the catheter and the constant rod for the whole length.
#include "cathlab/nav/model.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace cathlab::nav {

namespace {
// halvings before the relaxation's line search gives up and the shift grows; the navigation
// figures and digests (docs/nav.md) are measured with 30, the rod's default is 40
constexpr int kLineSearchTrials = 30;
}  // namespace

std::string validate_settings(const Settings& s) {
  auto pos = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!pos(s.head_element_m)) return "settings.head_element_m must be > 0";
  if (!(s.head_region_m >= 0.0) || !std::isfinite(s.head_region_m)) return "settings.head_region_m must be >= 0";
  if (!(s.head_margin_m >= 0.0) || !std::isfinite(s.head_margin_m)) return "settings.head_margin_m must be >= 0";
  if (!pos(s.tip_element_m)) return "settings.tip_element_m must be > 0";
  if (!pos(s.shaft_element_m) || s.shaft_element_m < s.head_element_m)
    return "settings.shaft_element_m must be >= head_element_m";
  if (!pos(s.wall_alpha)) return "settings.wall_alpha must be > 0";
  if (s.gauss_points < 1 || s.gauss_points > 4) return "settings.gauss_points must be 1..4";
  if (!pos(s.sheath_clearance_m)) return "settings.sheath_clearance_m must be > 0";
  if (!(s.contact_distance_m >= 0.0)) return "settings.contact_distance_m must be >= 0";
  if (!(s.wall_friction >= 0.0) || !(s.wall_friction <= 2.0)) return "settings.wall_friction must be 0..2";
  if (!pos(s.friction_slip_m)) return "settings.friction_slip_m must be > 0";
  if (!pos(s.max_push_substep_m)) return "settings.max_push_substep_m must be > 0";
  if (!pos(s.max_twist_substep_rad)) return "settings.max_twist_substep_rad must be > 0";
  if (s.max_halvings < 0 || s.max_halvings > 30) return "settings.max_halvings must be 0..30";
  if (!pos(s.max_penetration_m)) return "settings.max_penetration_m must be > 0";
  if (s.max_alpha_raises < 0 || s.max_alpha_raises > 6) return "settings.max_alpha_raises must be 0..6";
  if (!pos(s.force_tolerance_n)) return "settings.force_tolerance_n must be > 0";
  if (s.max_iterations < 1) return "settings.max_iterations must be >= 1";
  if (s.plain_newton_iterations < 0) return "settings.plain_newton_iterations must be >= 0";
  if (s.step_iteration_budget < 0) return "settings.step_iteration_budget must be >= 0";
  if (!(s.step_time_budget_s >= 0.0) || !std::isfinite(s.step_time_budget_s))
    return "settings.step_time_budget_s must be >= 0";
  if (!pos(s.max_newton_move_m)) return "settings.max_newton_move_m must be > 0";
  if (!pos(s.max_newton_rotation_rad)) return "settings.max_newton_rotation_rad must be > 0";
  if (s.penalty_iterations < 1) return "settings.penalty_iterations must be >= 1";
  if (!(s.initial_inserted_m >= 0.0) || !std::isfinite(s.initial_inserted_m))
    return "settings.initial_inserted_m must be >= 0";
  return {};
}

double fine_region_m(const CatheterDef& c, const Settings& s) {
  // the preformed head is where the reference curve bends: a coarse element there would cut its
  // curves (and the wall sees the chord); behind it the catheter is straight and fine elements
  // only matter near the tip, where it meets ostia and walls
  return std::max(s.head_region_m, c.head_length() + s.head_margin_m);
}

std::vector<double> node_coordinates(const CatheterDef& c, const Settings& s) {
  // from the tip backwards: fine over the head region, then growing by <= 1.5 per element to the
  // shaft length, which runs to the hub; the last (hub) element takes the remainder
  std::vector<double> back;  // distances from the tip
  double x = 0.0, h = s.head_element_m;
  back.push_back(0.0);
  if (s.tip_element_m < h) {
    back.push_back(s.tip_element_m);
    x = s.tip_element_m;
  }
  const double region = fine_region_m(c, s);
  while (x < c.length_m) {
    if (x >= region) h = std::min(s.shaft_element_m, 1.5 * h);
    double nx = x + h;
    if (nx > c.length_m - 0.5 * h) nx = c.length_m;
    back.push_back(nx);
    x = nx;
  }
  std::vector<double> u(back.size());
  for (size_t i = 0; i < back.size(); ++i) u[i] = c.length_m - back[back.size() - 1 - i];
  u.front() = 0.0;
  return u;
}

int Model::first_for(double inserted_m) const {
  const double ustar = catheter.length_m - inserted_m;
  // last node with u <= u*
  auto it = std::upper_bound(u_node.begin(), u_node.end(), ustar + 1e-12);
  int f = static_cast<int>(it - u_node.begin()) - 1;
  return std::clamp(f, 0, nnode() - 2);
}

Model::Insertion Model::insertion_for(double inserted_m) const {
  const double ustar = catheter.length_m - inserted_m;
  const int f = first_for(inserted_m);
  if (u_node[f + 1] - ustar < settings.tip_element_m && f + 1 <= nnode() - 2) return {f + 1, u_node[f + 1]};
  return {f, std::max(ustar, u_node[f])};
}

std::shared_ptr<const Model> make_model(std::shared_ptr<const vessel::Scene> scene, const CatheterDef& catheter,
                                        const Settings& settings) {
  if (!scene) throw Error("scene: missing");
  if (const std::string e = validate_catheter(catheter); !e.empty()) throw Error(e);
  if (const std::string e = validate_settings(settings); !e.empty()) throw Error(e);
  auto m = std::make_shared<Model>();
  m->scene = scene;
  m->catheter = catheter;
  m->settings = settings;
  m->access_p = scene->access.p_W;
  m->access_dir = scene->access.dir_W.normalized();
  m->u_node = node_coordinates(catheter, settings);
  const int nn = static_cast<int>(m->u_node.size());
  // catheter frame in the world: shaft along the access direction, plane 0 bending towards a
  // fixed perpendicular (world +x projected, else +y); twist 0 means this roll
  const rod::Vec3 t = m->access_dir;
  rod::Vec3 y = rod::Vec3::UnitX() - t.x() * t;
  if (y.norm() < 0.3) y = rod::Vec3::UnitY() - t.y() * t;
  y.normalize();
  rod::Mat3 frame;
  frame.col(0) = t;
  frame.col(1) = y;
  frame.col(2) = t.cross(y);
  std::vector<rod::Vec3> ref(nn);
  std::vector<rod::Section> sec(nn - 1);
  for (int i = 0; i < nn; ++i) ref[i] = frame * reference_point(catheter, m->u_node[i]).p;
  for (int e = 0; e < nn - 1; ++e) sec[e] = section_at(catheter, 0.5 * (m->u_node[e] + m->u_node[e + 1]));
  m->elem_friction.resize(nn - 1);
  for (int e = 0; e < nn - 1; ++e) {
    const double z = zone_at(catheter, 0.5 * (m->u_node[e] + m->u_node[e + 1])).wall_friction;
    m->elem_friction[e] = z >= 0.0 ? z : settings.wall_friction;
  }
  if (const std::string e = rod::build_model(m->rod, ref, sec, settings.variant, y); !e.empty())
    throw Error("catheter '" + catheter.name + "': " + e);
  // M_i straight: element e's material frame M_e R_e equal to the shaft frame R_0
  m->straight_rot.resize(nn);
  const rod::Mat3 r0 = m->rod.elem[0].frame;
  for (int i = 0; i < nn; ++i) m->straight_rot[i] = r0 * m->rod.elem[std::min(i, nn - 2)].frame.transpose();
  m->feeds_unstrained.assign(nn - 1, 1);
  for (int e = 0; e + 1 < nn - 1; ++e)
    m->feeds_unstrained[e] = (m->rod.elem[e + 1].frame - m->rod.elem[e].frame).cwiseAbs().maxCoeff() < 1e-12 ? 1 : 0;
  for (const auto& ep : m->rod.elem) m->max_radius_m = std::max(m->max_radius_m, ep.radius);
  m->sheath_radius_m = m->max_radius_m + settings.sheath_clearance_m;
  m->min_inserted_m = catheter.length_m - m->u_node[nn - 2];
  m->max_inserted_m = catheter.length_m - m->u_node[1];
  m->head_first_node = 0;
  for (int i = 0; i < nn; ++i)
    if (catheter.length_m - m->u_node[i] <= fine_region_m(catheter, settings) + 1e-12) {
      m->head_first_node = i;
      break;
    }
  // Newton settings: the rod measures forces in EI/L^2 and torques in EI/L
  rod::SolverSettings& so = m->solver;
  so.max_iterations = settings.max_iterations;
  so.tolerance = settings.force_tolerance_n / m->rod.force_scale;
  so.max_rotation_step = settings.max_newton_rotation_rad;
  so.max_displacement_step = settings.max_newton_move_m / m->rod.length;
  so.load_steps = 1;
  so.max_cuts = 0;
  // the relaxation's loop shape (relax.cpp): tests on each assembly before it is factored, an
  // assembly reused until a step is taken and left as the converged state's, plain iterations
  // without the position re-solve first, fewer line-search trials
  so.test_before_factor = true;
  so.reuse_assembly = true;
  so.plain_iterations = settings.plain_newton_iterations;
  so.line_search_trials = kLineSearchTrials;
  return m;
}

}  // namespace cathlab::nav
