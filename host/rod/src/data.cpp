// data — sizing and resetting the mutable rod state.
#include "cathlab/rod/data.hpp"

#include "cathlab/rod/rotation.hpp"

namespace cathlab::rod {

void make_data(const RodModel& m, RodData& d) {
  const int nn = m.nnode(), ne = m.nelem();
  d.pos.assign(nn, Vec3::Zero());
  d.rot.assign(nn, Mat3::Identity());
  d.spin.assign(nn, Vec3::Zero());
  d.force.assign(nn, Vec3::Zero());
  d.torque.assign(nn, Vec3::Zero());
  d.strain.assign(ne, Vec6::Zero());
  d.elem_energy.assign(ne, 0.0);
  d.grad.assign(nn, Vec6::Zero());
  d.step.assign(nn, Vec6::Zero());
  d.rhs.assign(nn, Vec6::Zero());
  d.kinv_bt.assign(kMaxConstraints, std::vector<Vec6>(nn, Vec6::Zero()));
  d.trial_pos = d.pos;
  d.trial_rot = d.rot;
  d.trial_spin = d.spin;
  d.saved_trial_pos = d.pos;
  d.saved_pos = d.pos;
  d.saved_rot = d.rot;
  d.saved_spin = d.spin;
  d.hess.resize(nn);
  d.constraints.clear();
  d.constraints.reserve(kMaxConstraints);
  d.first = 0;
  d.clamped = true;
  reset_state(m, d);
}

void reset_state(const RodModel& m, RodData& d) {
  for (int i = 0; i < m.nnode(); ++i) {
    d.pos[i] = m.ref_pos[i];
    d.rot[i].setIdentity();
    d.spin[i].setZero();
  }
  d.clamp_pos = d.pos[d.first];
  d.clamp_rot = d.rot[d.first];
}

bool set_first_active(const RodModel& m, RodData& d, int first) {
  if (first < 0 || first > m.nnode() - 2) return false;
  const int old = d.first;
  const Vec3 po = d.pos[old], qo = m.ref_pos[old];
  const Mat3 mo = d.rot[old];
  for (int i = first; i < old; ++i) {
    d.pos[i] = po + mo * (m.ref_pos[i] - qo);
    d.rot[i] = mo;
    d.spin[i] = d.spin[old];
  }
  d.first = first;
  d.clamp_pos = d.pos[first];
  d.clamp_rot = d.rot[first];
  return true;
}

void copy_to_trial(RodData& d, int from, int hi) {
  for (int i = from; i <= hi; ++i) {
    d.trial_pos[i] = d.pos[i];
    d.trial_rot[i] = d.rot[i];
    d.trial_spin[i] = d.spin[i];
  }
}

void set_trial(RodData& d, int from, int lo, int hi, double t) {
  copy_to_trial(d, from, hi);
  for (int i = lo; i <= hi; ++i) {
    d.trial_pos[i] += t * d.step[i].head<3>();
    rotate_left(d.trial_rot[i], t * d.step[i].tail<3>());
    d.trial_spin[i] += t * d.step[i].tail<3>();
  }
}

void take_trial(RodData& d, int lo, int hi) {
  for (int i = lo; i <= hi; ++i) {
    d.pos[i] = d.trial_pos[i];
    d.rot[i] = d.trial_rot[i];
    d.spin[i] = d.trial_spin[i];
  }
}

}  // namespace cathlab::rod
