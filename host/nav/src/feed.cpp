// feed — insertion through the sheath (paper eq. 24): move node `first` and the clamp.
#include <Eigen/Geometry>

#include "stages.hpp"

namespace cathlab::nav {

rod::Vec6 feed(const Model& m, State& st, double inserted_m, double twist_rad) {
  rod::RodData& d = st.rod;
  const double len = m.catheter.length_m;
  const int f_old = d.first;
  const int f_new = m.first_for(inserted_m);
  // elements fed in: the nodes between the new and the old insertion node come out of the hub
  // side straight on the axis, in line with the old insertion node, twisted like it
  if (f_new < f_old) {
    const double ustar_old = len - st.inserted_m;
    const rod::Mat3 tw = rod::expmap(st.twist_rad * m.access_dir);
    for (int i = f_new; i < f_old; ++i) {
      d.pos[i] = m.access_p + (m.u_node[i] - ustar_old) * m.access_dir;
      d.rot[i] = tw * m.straight_rot[i];
      d.spin[i] = d.spin[f_old];
      st.contact[i] = 0;
      st.hint[i] = st.hint[f_old];
    }
  }
  d.first = f_new;
  // the new insertion node's prescribed pose, (u - u*) behind the access point
  const double ustar = len - inserted_m;
  d.clamp_pos = m.access_p + (m.u_node[f_new] - ustar) * m.access_dir;
  d.clamp_rot = rod::expmap(twist_rad * m.access_dir) * m.straight_rot[f_new];
  d.clamped = true;
  rod::Vec6 x1;
  x1.head<3>() = d.clamp_pos - d.pos[f_new];
  x1.tail<3>() = rod::logmap(d.clamp_rot * d.rot[f_new].transpose());
  st.inserted_m = inserted_m;
  st.twist_rad = twist_rad;
  return x1;
}

}  // namespace cathlab::nav
