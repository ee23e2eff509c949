// engine — the thin driver: feed insertion -> place -> relax -> report, with substeps that are
// undone and halved when they fail.
#include "cathlab/nav/engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "stages.hpp"

namespace cathlab::nav {

namespace {

void save(State& st) {
  const rod::RodData& d = st.rod;
  std::copy(d.pos.begin(), d.pos.end(), st.save_pos.begin());
  std::copy(d.rot.begin(), d.rot.end(), st.save_rot.begin());
  std::copy(d.spin.begin(), d.spin.end(), st.save_spin.begin());
  st.save_first = d.first;
  st.save_first_u = st.first_u_m;
  st.save_inserted = st.inserted_m;
  st.save_twist = st.twist_rad;
}

// the clamp's reaction along the access direction: the gradient at the insertion node is the
// force the catheter exerts there (the last assembly is the converged state's, relax.cpp)
void set_insertion_load(const Model& m, State& st) {
  st.report.insertion_force_n = st.rod.grad[st.rod.first].head<3>().dot(m.access_dir);
  st.report.insertion_torque_nm = st.rod.grad[st.rod.first].tail<3>().dot(m.access_dir);
}

void restore(const Model& m, State& st) {
  rod::RodData& d = st.rod;
  std::copy(st.save_pos.begin(), st.save_pos.end(), d.pos.begin());
  std::copy(st.save_rot.begin(), st.save_rot.end(), d.rot.begin());
  std::copy(st.save_spin.begin(), st.save_spin.end(), d.spin.begin());
  d.first = st.save_first;
  st.first_u_m = st.save_first_u;
  set_insertion_element(m, st);
  st.inserted_m = st.save_inserted;
  st.twist_rad = st.save_twist;
  d.clamp_pos = d.pos[d.first];
  d.clamp_rot = d.rot[d.first];
  // the rod's matrix and the cached flags belong to the undone attempt
  st.tangent_ok = false;
  st.free_equilibrium = false;
}

}  // namespace

Engine::Engine(std::shared_ptr<const vessel::Scene> scene, const CatheterDef& catheter, const Settings& settings)
    : Engine(make_model(std::move(scene), catheter, settings)) {}

Engine::Engine(std::shared_ptr<const Model> model) : model_(std::move(model)) {
  const Model& m = *model_;
  wall_ = std::make_unique<WallPotential>(m);
  const int nn = m.nnode();
  rod::make_data(m.rod, state_.rod);
  // every assembly of the state is on elastic + wall energy with the settings' Gauss rule
  // (the tangential placement's and the semi-implicit sweep's elastic matrices: assemble_elastic)
  state_.rod.potential = wall_.get();
  state_.rod.gauss_points = m.settings.gauss_points;
  state_.rodm = m.rod;
  state_.hint.assign(nn, vessel::Hint{});
  state_.wall_d.assign(nn, -1.0);
  state_.wall_n.assign(nn, rod::Vec3::UnitX());
  state_.contact.assign(nn, 0);
  state_.wall_force.assign(nn, rod::Vec3::Zero());
  state_.mid_d.assign(nn, -1.0);
  state_.node_p0.assign(nn, rod::Vec3::Zero());
  state_.mid_p0.assign(nn, rod::Vec3::Zero());
  state_.node_d0.assign(nn, std::numeric_limits<double>::infinity());
  state_.mid_d0.assign(nn, std::numeric_limits<double>::infinity());
  state_.save_pos.assign(nn, rod::Vec3::Zero());
  state_.save_spin.assign(nn, rod::Vec3::Zero());
  state_.save_rot.assign(nn, rod::Mat3::Identity());
  reset();
}

Engine::~Engine() = default;

double Engine::node_radius(int i) const {
  const int ne = model_->rod.nelem();
  return model_->rod.elem[std::clamp(i, 0, ne - 1)].radius;
}

double Engine::element_twist(int e) const { return state_.rod.strain[e](3); }

const StepReport& Engine::reset(double inserted_m, double twist_rad) {
  const Model& m = *model_;
  State& st = state_;
  rod::RodData& d = st.rod;
  const auto t0 = std::chrono::steady_clock::now();
  // straight in the sheath with only the tip element out
  const double ins0 = m.min_inserted_m;
  const double ustar = m.catheter.length_m - ins0;
  const rod::Mat3 tw = rod::expmap(twist_rad * m.access_dir);
  for (int i = 0; i < m.nnode(); ++i) {
    d.pos[i] = m.access_p + (m.u_node[i] - ustar) * m.access_dir;
    d.rot[i] = tw * m.straight_rot[i];
    d.spin[i].setZero();
    st.hint[i] = vessel::Hint{};
    st.contact[i] = 0;
  }
  const Model::Insertion in = m.insertion_for(ins0);
  d.first = in.first;
  st.first_u_m = in.u_m;
  set_insertion_element(m, st);
  d.pos[d.first] = m.access_p + (in.u_m - ustar) * m.access_dir;
  d.clamp_pos = d.pos[d.first];
  d.clamp_rot = d.rot[d.first];
  st.inserted_m = ins0;
  st.twist_rad = twist_rad;
  st.warnings = 0;
  st.report.friction_samples = wall_->anchor_friction(st.rod, st.rodm);
  relax(m, st);
  measure(m, st, *wall_);
  set_insertion_load(m, st);
  st.target_inserted_m = ins0;
  st.target_twist_rad = twist_rad;
  set_target(inserted_m, twist_rad);
  st.report.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st.report;
}

const StepReport& Engine::set_target(double inserted_m, double twist_rad) {
  const Model& m = *model_;
  double ins = std::isfinite(inserted_m) ? inserted_m : state_.target_inserted_m;
  state_.target_inserted_m = std::clamp(ins, m.min_inserted_m, m.max_inserted_m);
  state_.target_twist_rad = std::isfinite(twist_rad) ? twist_rad : state_.target_twist_rad;
  run_to_target();
  return state_.report;
}

const StepReport& Engine::step(double push_m, double twist_rad) {
  return set_target(state_.target_inserted_m + (std::isfinite(push_m) ? push_m : 0.0),
                    state_.target_twist_rad + (std::isfinite(twist_rad) ? twist_rad : 0.0));
}

bool Engine::substep(double inserted_m, double twist_rad, int& iterations) {
  const Model& m = *model_;
  State& st = state_;
  const int old_first = st.rod.first;
  const bool was_free = st.free_equilibrium && m.settings.rigid_when_free;
  // friction is anchored at the state this substep starts from (wall.hpp)
  st.report.friction_samples = wall_->anchor_friction(st.rod, st.rodm);
  const rod::Vec6 x1 = feed(m, st, inserted_m, twist_rad);
  // elements fed in straight must be unstrained too (a preformed head comes in straightened)
  bool free_now = was_free;
  for (int e = st.rod.first; e < old_first && free_now; ++e) free_now = m.feeds_unstrained[e] != 0;
  if (free_now && move_rigidly_if_free(st, *wall_)) {
    // stress free before, rigidly moved, nothing can touch: the exact equilibrium
    ++st.rigid_substeps;
    st.tangent_ok = false;
    measure(m, st, *wall_);
    st.report.insertion_force_n = 0.0;
    st.report.insertion_torque_nm = 0.0;
    if (std::isfinite(st.report.max_penetration_m) && st.report.max_penetration_m <= m.settings.max_penetration_m)
      return true;
  } else if (free_now) {
    // the rigid move is still the best guess; relax from it
  } else {
    place(m, st, x1, old_first);
  }
  const rod::Status s = relax(m, st);
  iterations += s.iterations;
  st.report.residual = s.residual;
  bool finite = true;
  for (int i = st.rod.first; i <= m.nnode() - 1 && finite; ++i)
    finite = st.rod.pos[i].allFinite() && st.rod.rot[i].allFinite();
  if (!finite) return false;
  measure(m, st, *wall_);
  // a converged state still too far out: stiffen the wall locally (penetration ~ 1/alpha) and
  // relax again from here; the scene's alpha is restored for the next substep
  int raised = 0;
  rod::Status s2 = s;
  while (s2.converged && st.report.max_penetration_m > m.settings.max_penetration_m && raised < m.settings.max_alpha_raises) {
    wall_->set_alpha(wall_->alpha() * 10.0);
    ++raised;
    s2 = relax(m, st);
    iterations += s2.iterations;
    measure(m, st, *wall_);
  }
  if (raised > 0) {
    wall_->set_alpha(m.settings.wall_alpha);
    st.report.alpha_raises += raised;
  }
  if (!s2.converged) {
    ++st.failed_unconverged;
    return false;
  }
  set_insertion_load(m, st);
  if (!(std::isfinite(st.report.max_penetration_m) && st.report.max_penetration_m <= m.settings.max_penetration_m)) {
    ++st.failed_outside;
    return false;
  }
  return true;
}

void Engine::run_to_target() {
  const Model& m = *model_;
  const Settings& cfg = m.settings;
  State& st = state_;
  StepReport& rep = st.report;
  const auto t0 = std::chrono::steady_clock::now();
  const double base_ins = st.inserted_m, base_tw = st.twist_rad;
  const double dins = st.target_inserted_m - base_ins, dtw = st.target_twist_rad - base_tw;
  rep.ok = true;
  rep.reached = true;
  rep.newton_iterations = 0;
  rep.substeps = 0;
  rep.halvings = 0;
  rep.alpha_raises = 0;
  rep.budget_hit = false;
  if (dins != 0.0 || dtw != 0.0) {
    const double n = std::max({1.0, std::ceil(std::abs(dins) / cfg.max_push_substep_m - 1e-9),
                               std::ceil(std::abs(dtw) / cfg.max_twist_substep_rad - 1e-9)});
    const double full = 1.0 / n, finest = full / std::ldexp(1.0, cfg.max_halvings);
    double frac = full, done = 0.0;
    int iters = 0;
    const int budget = cfg.step_iteration_budget;
    const double time_budget = cfg.step_time_budget_s;
    while (done < 1.0 - 1e-12) {
      // bounded call: past the budget keep the last good state (it is measured: after an
      // accepted substep or a restore) and continue toward the target on the next call
      if (rep.substeps + rep.halvings > 0 &&
          ((budget > 0 && iters >= budget) ||
           (time_budget > 0.0 &&
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= time_budget))) {
        rep.reached = false;
        rep.budget_hit = true;
        break;
      }
      const double fstep = std::min(frac, 1.0 - done);
      const double to = (done + fstep >= 1.0 - 1e-12) ? 1.0 : done + fstep;
      save(st);
      if (substep(base_ins + to * dins, base_tw + to * dtw, iters)) {
        done = to;
        ++rep.substeps;
        frac = std::min(full, 2.0 * frac);  // grow back after a difficult stretch
        continue;
      }
      restore(m, st);
      ++rep.halvings;
      frac *= 0.5;
      if (frac < finest * (1.0 - 1e-9)) {
        // give up for now: keep the last good state, the next call tries again
        relax(m, st);
        measure(m, st, *wall_);
        // that relaxation runs at the scene's alpha: a state that met the limit only with a
        // raised alpha can settle back out past it (0.10015 mm seen); then keep it as it was
        bool finite = std::isfinite(rep.max_penetration_m);
        for (int i = st.rod.first; i < m.nnode() && finite; ++i)
          finite = st.rod.pos[i].allFinite() && st.rod.rot[i].allFinite();
        if (!finite || rep.max_penetration_m > cfg.max_penetration_m) {
          restore(m, st);
          measure(m, st, *wall_);
        }
        rep.ok = false;
        rep.reached = false;
        ++st.warnings;
        break;
      }
      measure(m, st, *wall_);
    }
    rep.newton_iterations = iters;
  }
  rep.inserted_m = st.inserted_m;
  rep.twist_rad = st.twist_rad;
  rep.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace cathlab::nav
