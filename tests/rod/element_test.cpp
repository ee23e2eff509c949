// element + assembly: energy, gradient and Hessian consistent by central finite differences,
// for every variant, on deformed and curved states, with potential and dead loads.
#include "element.hpp"

#include <gtest/gtest.h>

#include <random>

#include "cathlab/rod/assemble.hpp"
#include "scenes.hpp"

namespace cathlab::rod {
namespace {

using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

struct ElemState {
  Vec3 pa, pb;
  Mat3 ma, mb;
};

// perturb DOF k of (dp_a, a, dp_b, b) by h
ElemState perturbed(const ElemState& s, int k, double h) {
  ElemState o = s;
  const Vec3 e = Vec3::Unit(k % 3) * h;
  switch (k / 3) {
    case 0: o.pa += e; break;
    case 1: o.ma = expmap(e) * o.ma; break;
    case 2: o.pb += e; break;
    default: o.mb = expmap(e) * o.mb; break;
  }
  return o;
}

void eval(Variant v, const ElementProps& ep, const ElemState& s, Vec12& g, Mat12& h, double& e) {
  detail::ElementEval ev;
  detail::element_eval(v, ep, s.pa, s.pb, s.ma, s.mb, true, ev);
  e = ev.energy;
  g << ev.grad_a, ev.grad_b;
  h << ev.h_aa, ev.h_ab, ev.h_ab.transpose(), ev.h_bb;
}

class ElementFD : public ::testing::TestWithParam<Variant> {};

TEST_P(ElementFD, GradientAndHessianMatchFiniteDifferences) {
  const Variant v = GetParam();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // a slanted element with a moderately soft axial stiffness so every term matters
  const double l = 0.1;
  std::vector<Vec3> q = {Vec3(0.2, -0.1, 0.3), Vec3(0.2, -0.1, 0.3) + l * Vec3(0.6, 0.8, 0.0)};
  Section sec = test::section_for(2.0, l, 400.0);
  RodModel m;
  ASSERT_EQ(build_model(m, q, {sec}, v, Vec3(0, 0, 1)), "");
  const ElementProps& ep = m.elem[0];
  for (int trial = 0; trial < 20; ++trial) {
    // rotations up to ~1 rad overall and ~0.6 rad relative; chord stretched and sheared
    ElemState s;
    s.ma = expmap(Vec3(u(rng), u(rng), u(rng)));
    s.mb = expmap(0.6 * Vec3(u(rng), u(rng), u(rng))) * s.ma;
    s.pa = q[0] + 0.01 * Vec3(u(rng), u(rng), u(rng));
    s.pb = s.pa + s.ma * (q[1] - q[0]) * (1.0 + 0.1 * u(rng)) + 0.02 * Vec3(u(rng), u(rng), u(rng));
    Vec12 g;
    Mat12 h;
    double e;
    eval(v, ep, s, g, h, e);
    ASSERT_TRUE(h.isApprox(h.transpose(), 1e-12));
    // central differences: truncation h^2 f'''/6 and round-off eps f / h are both < 1e-8
    // relative at h = 1e-5 (lengths scaled by l); a wrong term is O(1) relative
    Vec12 gfd;
    Mat12 hfd;
    for (int k = 0; k < 12; ++k) {
      const double hk = (k / 3) % 2 == 0 ? 1e-5 * l : 1e-5;
      Vec12 gp, gm;
      Mat12 tmp;
      double ep_, em_;
      eval(v, ep, perturbed(s, k, hk), gp, tmp, ep_);
      eval(v, ep, perturbed(s, k, -hk), gm, tmp, em_);
      // the Hessian is that of f(delta) = E(exp(delta) M): at delta = h e_k its rotation gradient
      // is J_l(h e_k)^T times the trivialised gradient (J_l^T = I - [x]/2 + O(x^2), even terms
      // cancel in the central difference)
      if ((k / 3) % 2 == 1) {
        const int o = 3 * (k / 3);
        const Vec3 x = Vec3::Unit(k % 3) * hk;
        gp.segment<3>(o) = (Mat3::Identity() - 0.5 * hat(x)) * gp.segment<3>(o).eval();
        gm.segment<3>(o) = (Mat3::Identity() + 0.5 * hat(x)) * gm.segment<3>(o).eval();
      }
      gfd(k) = (ep_ - em_) / (2 * hk);
      hfd.col(k) = (gp - gm) / (2 * hk);
    }
    const double gscale = g.cwiseAbs().maxCoeff(), hscale = h.cwiseAbs().maxCoeff();
    EXPECT_LT((g - gfd).cwiseAbs().maxCoeff(), 1e-6 * gscale) << variant_name(v) << " trial " << trial;
    EXPECT_LT((h - hfd).cwiseAbs().maxCoeff(), 1e-6 * hscale) << variant_name(v) << " trial " << trial << "\n"
                                                              << h - hfd;
  }
}

TEST_P(ElementFD, RigidMotionIsStrainFree) {
  const Variant v = GetParam();
  RodModel m = test::straight_rod(1, v, 0.2);
  const Mat3 g = expmap(Vec3(0.3, -2.0, 1.1));
  const Vec3 c(1.0, 2.0, -3.0);
  const Vec6 s = detail::element_strain(v, m.elem[0], c + g * m.ref_pos[0], c + g * m.ref_pos[1], g, g);
  EXPECT_LT(s.norm(), 1e-15);
}

INSTANTIATE_TEST_SUITE_P(Variants, ElementFD, ::testing::Values(Variant::paper, Variant::leftlog, Variant::midpoint),
                         [](const auto& v) { return std::string(variant_name(v.param)); });

// a smooth non-quadratic test potential: P = a/4 |x - c|^4 + b (x . n) r
struct QuarticPotential : ExternalPotential {
  Vec3 c = Vec3(0.3, 0.1, -0.2), n = Vec3(0.0, 0.6, 0.8);
  double a = 50.0, b = 3.0;
  void sample(SampleId, const Vec3& p, double r, PotentialSample& o) const override {
    const Vec3 d = p - c;
    const double d2 = d.squaredNorm();
    o.value = 0.25 * a * d2 * d2 + b * p.dot(n) * r;
    o.gradient = a * d2 * d + b * r * n;
    o.hessian = a * (d2 * Mat3::Identity() + 2.0 * d * d.transpose());
  }
};

TEST(AssemblyFD, WholeRodWithPotentialGravityAndLoads) {
  // curved reference (an arc of 6 elements), deformed state, all load kinds
  std::vector<Vec3> q;
  for (int i = 0; i <= 6; ++i) {
    const double th = 0.15 * i;
    q.emplace_back(std::sin(th), 1.0 - std::cos(th), 0.0);
  }
  std::vector<Section> secs(6, test::section_for(1.0, 1.0, 1e4));
  for (auto& s : secs) s.density = 1000.0;
  secs[5].outer_diameter *= 0.7;  // a soft tip
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  QuarticPotential pot;
  for (Variant v : {Variant::paper, Variant::leftlog, Variant::midpoint}) {
    RodModel m;
    ASSERT_EQ(build_model(m, q, secs, v), "");
    RodData d;
    make_data(m, d);
    d.potential = &pot;
    d.gauss_points = 3;
    d.gravity = Vec3(0, -9.81, 0);
    for (int i = 0; i < m.nnode(); ++i) {
      d.pos[i] += 0.02 * Vec3(u(rng), u(rng), u(rng));
      d.rot[i] = expmap(0.3 * Vec3(u(rng), u(rng), u(rng)));
      d.force[i] = Vec3(u(rng), u(rng), u(rng));
      d.torque[i] = 0.1 * Vec3(u(rng), u(rng), u(rng));
      d.spin[i] = Vec3(u(rng), u(rng), u(rng));
    }
    d.first = 1;  // node 0 inactive: must not contribute
    const double lf = 0.7;
    assemble(m, d, lf, true);
    const int nn = m.nnode(), lo = d.first;
    // dense copies of gradient and Hessian over active nodes
    const int nd = 6 * (nn - lo);
    Eigen::VectorXd g(nd);
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(nd, nd);
    for (int i = lo; i < nn; ++i) {
      g.segment<6>(6 * (i - lo)) = d.grad[i];
      h.block<6, 6>(6 * (i - lo), 6 * (i - lo)) = d.hess.diag[i];
      if (i + 1 < nn) {
        h.block<6, 6>(6 * (i - lo), 6 * (i + 1 - lo)) = d.hess.off[i];
        h.block<6, 6>(6 * (i + 1 - lo), 6 * (i - lo)) = d.hess.off[i].transpose();
      }
    }
    Eigen::VectorXd gfd(nd);
    Eigen::MatrixXd hfd(nd, nd);
    const double hstep = 1e-6;
    for (int k = 0; k < nd; ++k) {
      const int node = lo + k / 6, c = k % 6;
      auto at = [&](double sgn, Eigen::VectorXd* grad) {
        RodData t = d;
        if (c < 3) t.pos[node](c) += sgn * hstep;
        else {
          const Vec3 w = Vec3::Unit(c - 3) * sgn * hstep;
          t.rot[node] = expmap(w) * t.rot[node];
          t.spin[node] += w;
        }
        const double e = assemble(m, t, lf, false);
        if (grad != nullptr) {
          for (int i = lo; i < nn; ++i) grad->segment<6>(6 * (i - lo)) = t.grad[i];
          if (c >= 3) {  // gradient of f(delta) = E(exp(delta) M), see ElementFD
            const Vec3 x = Vec3::Unit(c - 3) * sgn * hstep;
            grad->segment<3>(6 * (node - lo) + 3) = (Mat3::Identity() - 0.5 * hat(x)) * t.grad[node].tail<3>();
          }
        }
        return e;
      };
      Eigen::VectorXd gp(nd), gm(nd);
      const double ep = at(1.0, &gp), em = at(-1.0, &gm);
      gfd(k) = (ep - em) / (2 * hstep);
      hfd.col(k) = (gp - gm) / (2 * hstep);
    }
    // energy check of energy_at on the same state
    EXPECT_NEAR(energy_at(m, d, lf, d.pos, d.rot, d.spin), assemble(m, d, lf, false), 1e-12 * std::abs(d.elastic_energy) + 1e-12);
    EXPECT_LT((g - gfd).cwiseAbs().maxCoeff(), 1e-6 * g.cwiseAbs().maxCoeff()) << variant_name(v);
    // dead torques have no Hessian (their work is linear in the accumulated spin)
    EXPECT_LT((h - hfd).cwiseAbs().maxCoeff(), 1e-6 * h.cwiseAbs().maxCoeff()) << variant_name(v);
  }
}

}  // namespace
}  // namespace cathlab::rod
