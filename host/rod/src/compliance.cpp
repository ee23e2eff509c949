// compliance — Appendix B composition and the static-condensation reference it must equal.
#include "cathlab/rod/compliance.hpp"

#include <Eigen/Cholesky>

#include "element.hpp"

namespace cathlab::rod {

Mat6 element_compliance(const RodModel& m, const RodData& d, int e) {
  detail::ElementEval ev;
  detail::element_eval(m.variant, m.elem[e], d.pos[e], d.pos[e + 1], d.rot[e], d.rot[e + 1], true, ev,
                       /*geometric=*/false);
  return ev.h_bb.llt().solve(Mat6::Identity());
}

Mat6 span_compliance(const RodModel& m, const RodData& d, int first, int last) {
  Mat6 c = Mat6::Zero();
  for (int e = first; e < last; ++e) {
    Mat6 t = Mat6::Identity();
    t.topRightCorner<3, 3>() = -hat(d.pos[e + 1] - d.pos[e]);
    c = element_compliance(m, d, e) + t * c * t.transpose();
  }
  return c;
}

Mat6 span_compliance_condensed(const RodModel& m, const RodData& d, int first, int last) {
  BlockTridiag k;
  k.resize(m.nnode());
  k.set_zero(first, last);
  detail::ElementEval ev;
  for (int e = first; e < last; ++e) {
    detail::element_eval(m.variant, m.elem[e], d.pos[e], d.pos[e + 1], d.rot[e], d.rot[e + 1], true, ev, false);
    k.diag[e] += ev.h_aa;
    k.off[e] += ev.h_ab;
    k.diag[e + 1] += ev.h_bb;
  }
  Mat6 c = Mat6::Zero();
  if (!k.factor(first + 1, last, 0.0)) return c;
  std::vector<Vec6> x(m.nnode(), Vec6::Zero());
  for (int j = 0; j < 6; ++j) {
    for (int i = first + 1; i <= last; ++i) x[i].setZero();
    x[last](j) = 1.0;
    k.solve(first + 1, last, x, x);
    c.col(j) = x[last];
  }
  return c;
}

}  // namespace cathlab::rod
