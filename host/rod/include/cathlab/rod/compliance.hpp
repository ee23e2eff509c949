// compliance — effective compliance of a contact-free span (paper Appendix B), for reduced
// models that keep only the nodes in contact.
//   element:   C_e = (K_e,bb)^{-1}, K_e,bb the right-node block of the material stiffness
//              D^T K D (eq. 22) with the left node held;
//   chain:     C_eff = C_b + T_v C_a T_v^T, T_v = [[I, -[v]], [0, I]], v the current chord of b
//              (eqs. 51-52), applied element by element from the held node.
// Both use the current configuration (positions and rotations in `d`), so a curved or deformed
// span works; the geometric (load-dependent) stiffness is not part of it, as in the paper.
#pragma once

#include "cathlab/rod/data.hpp"

namespace cathlab::rod {

// 6x6 compliance of element e: (dx, dtheta) of node e+1 per (force, torque) there, node e held
Mat6 element_compliance(const RodModel& m, const RodData& d, int e);

// composed compliance of nodes first..last (first held, load at last), eq. 51; no allocation
Mat6 span_compliance(const RodModel& m, const RodData& d, int first, int last);

// the same quantity by static condensation of the assembled material stiffness of the span
// (block-tridiagonal factor + solve; allocates its own workspace): the check of eq. 51
Mat6 span_compliance_condensed(const RodModel& m, const RodData& d, int first, int last);

}  // namespace cathlab::rod
