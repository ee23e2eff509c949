// assemble — total energy of the active rod, its gradient and block-tridiagonal Hessian
// (paper eqs. 15-22: elastic energy per element, external potential integrated along each
// element, dead loads), over nodes d.first .. nnode-1.
//   E = sum_e E_e(strain) + sum_e sum_g w_g l_e P(x_g) - lf * (sum_i F_i.p_i + tau_i.spin_i
//       + sum_e rho A_e l_e g.(p_e + p_{e+1})/2)
// Dead torques do path-dependent work; spin_i accumulates the applied rotation increments so
// that energy and gradient stay consistent along any Newton path (their Hessian is zero).
#pragma once

#include "cathlab/rod/data.hpp"

namespace cathlab::rod {

// assembles energy (returned), d.grad and, if hessian, d.hess on the active nodes; also fills
// d.strain, d.elem_energy and the energy parts. Returns +inf if anything is not finite.
double assemble(const RodModel& m, RodData& d, double load_factor, bool hessian);

// the same at other state arrays (e.g. a line-search trial); outputs still go to d
double assemble_at(const RodModel& m, RodData& d, double load_factor, bool hessian, const std::vector<Vec3>& pos,
                   const std::vector<Mat3>& rot, const std::vector<Vec3>& spin);

// energy only, at the given state arrays (the line search's trial point); no outputs written
double energy_at(const RodModel& m, const RodData& d, double load_factor, const std::vector<Vec3>& pos,
                 const std::vector<Mat3>& rot, const std::vector<Vec3>& spin);

// the element kernel assemble / energy_at use: "avx512", "avx2" or "sse2" (packed across
// elements, host/rod/src/element_soa.hpp) or "scalar" (element_eval, the reference). Default:
// the widest this CPU runs; the environment variable CATHLAB_ROD_KERNEL (one of those names)
// caps it, read once (valgrind cannot run AVX-512: CATHLAB_ROD_KERNEL=avx2 or sse2 there).
// The leftlog variant always uses the scalar kernel.
const char* element_kernel();
// selects a kernel by name for the whole process (tests, benchmarks); false, nothing changed,
// for an unknown name or one this CPU cannot run
bool set_element_kernel(const char* name);

}  // namespace cathlab::rod
