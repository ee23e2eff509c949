// element — energy, gradient and Hessian of one element (internal; tests include it directly).
//
// DOFs of element e: (dp_e, a, dp_{e+1}, b), positions and world rotation increments with
// M' = exp([a]) M (the paper's M -> (I + dPhi) M, made exact). The Hessian is that of
// f(delta) = E(p + dp, exp(a) M_e, exp(b) M_{e+1}) at delta = 0, hence symmetric.
// Two layers of chain rule:
//   layer 2 (per variant): s(u, xi) with R' = exp(xi) R, its Jacobian S and the Hessian of
//           f.s for fixed f = K s (the geometric stiffness);
//   layer 1 (shared): with alpha = A^T a, beta = A^T b, w = A^T (dp_{e+1} - dp_e),
//           u' = exp(-alpha)(u + w), xi = log(exp(-alpha) exp(beta)) = beta - alpha - alpha x beta/2.
#pragma once

#include "cathlab/rod/model.hpp"

namespace cathlab::rod::detail {

struct ElementEval {
  double energy = 0.0;
  Vec6 strain = Vec6::Zero();
  Vec6 grad_a = Vec6::Zero();  // node e (force-like [N], torque-like [N m])
  Vec6 grad_b = Vec6::Zero();  // node e+1
  Mat6 h_aa, h_ab, h_bb;       // Hessian blocks (h_ba = h_ab^T)
  // if set (all three), the blocks go there instead: h_aa is added to *add_aa, h_ab and h_bb
  // assigned to *set_ab, *set_bb (assembly writes the element straight into the matrix)
  Mat6* add_aa = nullptr;
  Mat6* set_ab = nullptr;
  Mat6* set_bb = nullptr;
};

// K s for the stiffness pattern of element_stiffness() (see ElementProps::k): 8 products, not 36
Vec6 kmul(const Mat6& k, const Vec6& s);

// strain of the element only (energy-only path of the line search)
Vec6 element_strain(Variant v, const ElementProps& ep, const Vec3& pa, const Vec3& pb, const Mat3& ma,
                    const Mat3& mb);

// energy, gradient and (if hessian) Hessian blocks; geometric = false keeps only the material
// stiffness D^T K D (eq. 22), as the compliance of Appendix B uses
void element_eval(Variant v, const ElementProps& ep, const Vec3& pa, const Vec3& pb, const Mat3& ma,
                  const Mat3& mb, bool hessian, ElementEval& out, bool geometric = true);

// the packed kernels in use (assemble.cpp: rod::set_element_kernel, CATHLAB_ROD_KERNEL):
// 0 scalar (element_eval, the twisted factor), 1 sse2, 2 avx2, 3 avx512
int active_packed_kernel();

}  // namespace cathlab::rod::detail
