// fluoroscope — image-level checks: catheter where its nodes project, vessels invisible without
// contrast, downstream-only opacification, washout, C-arm motion, dose noise, filter, LIH,
// roadmap, determinism.
#include "cathlab/render/fluoroscope.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "cathlab/render/scenes.hpp"
#include "test_scenes.hpp"

namespace cathlab::render {
namespace {

constexpr int kN = 256;

FluoroParams quiet() {
  FluoroParams p;
  p.noise = false;
  p.hud = false;
  return p;
}

CArmPose small_field(double lao = 0.0, double cra = 0.0) {
  CArmPose c;
  c.lao_rad = lao;
  c.cranial_rad = cra;
  c.field_m = 0.12;
  c.isocentre_m = {0.0, 0.0, -0.01};
  return c;
}

// a catheter climbing the trunk and bending into the left branch, tip 1.5 cm into it
CatheterPose catheter_in_left_branch() {
  CatheterPose c;
  for (double z = -0.08; z < 0.0; z += 0.005) c.nodes_m.emplace_back(0.0005, 0.0, z);
  const Eigen::Vector3d dir = Eigen::Vector3d(-0.03, 0.0, 0.04).normalized();
  for (double s = 0.0; s <= 0.0151; s += 0.003) c.nodes_m.push_back(s * dir + Eigen::Vector3d(0.0, 0.0, 0.0));
  return c;
}

double distance_to_polyline(const Eigen::Vector2d& q, const std::vector<Eigen::Vector2d>& pl) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < pl.size(); ++i) {
    const Eigen::Vector2d ab = pl[i + 1] - pl[i];
    const double f = ab.squaredNorm() > 0 ? std::clamp((q - pl[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (q - (pl[i] + f * ab)).norm());
  }
  return best;
}

TEST(Fluoroscope, CatheterPixelsMatchTheProjectionOfItsNodes) {
  const Anatomy a = testing::y_tree();
  for (const auto& pose : {small_field(), small_field(0.5, 0.3), small_field(-0.8, -0.2)}) {
    Fluoroscope f(a, kN, kN, quiet());
    const CatheterPose cath = catheter_in_left_branch();
    FrameInput in;
    in.catheter = &cath;
    in.carm = pose;
    in.fluoro_pedal = true;
    f.render(in);
    const auto& tau = f.catheter_tau();
    std::vector<Eigen::Vector2d> pl;
    double r_px_max = 0.0;
    for (const auto& n : cath.nodes_m) {
      const auto p = f.carm().project(n);
      pl.push_back(p.pixel);
      r_px_max = std::max(r_px_max, cath.outer_radius_m * p.magnification / f.carm().pixel_pitch_m());
    }
    // every projected node inside the image lies on a dark catheter pixel: the chord at a pixel
    // centre <= 0.71 px from the axis is at least 2r sqrt(1 - (0.71 / r_px)^2)
    const double mu = FluoroParams{}.catheter_mu_per_m;
    const double min_tau = mu * 2.0 * cath.outer_radius_m * std::sqrt(1.0 - std::pow(0.71 / r_px_max, 2)) * 0.98;
    int checked = 0;
    // the end nodes lie on the flat end faces, so a pixel centre next to them may be just outside
    for (std::size_t k = 1; k + 1 < pl.size(); ++k) {
      const auto& q = pl[k];
      const int x = static_cast<int>(std::floor(q.x())), y = static_cast<int>(std::floor(q.y()));
      if (x < 0 || y < 0 || x >= kN || y >= kN) continue;
      EXPECT_GE(tau[y * kN + x], min_tau) << "node at " << q.transpose();
      ++checked;
    }
    EXPECT_GT(checked, 10);
    // and no catheter signal further from the projected polyline than its radius + a pixel
    int dark = 0;
    for (int y = 0; y < kN; ++y) {
      for (int x = 0; x < kN; ++x) {
        if (tau[y * kN + x] <= 0.0f) continue;
        ++dark;
        EXPECT_LE(distance_to_polyline({x + 0.5, y + 0.5}, pl), r_px_max + 1.0) << x << "," << y;
      }
    }
    EXPECT_GT(dark, 100);
  }
}

TEST(Fluoroscope, CArmRotationMovesTheTipMarkerAsProjected) {
  const Anatomy none;
  CatheterPose c;  // a short straight catheter off the isocentre, a 6 mm marker at its tip
  c.nodes_m = {{0.02, 0.03, -0.03}, {0.02, 0.03, -0.02}, {0.02, 0.03, -0.01}};
  c.tip_marker_length_m = 0.006;
  c.outer_radius_m = 0.0015;
  FluoroParams p = quiet();
  p.catheter_mu_per_m = 0.0;  // marker only: its centroid is the projected band centre
  Eigen::Vector2d prev_px, prev_proj;
  int k = 0;
  for (const auto& pose : {small_field(), small_field(0.6, 0.0), small_field(0.6, 0.35), small_field(-0.9, -0.3)}) {
    Fluoroscope f(none, kN, kN, p);
    FrameInput in;
    in.catheter = &c;
    in.carm = pose;
    in.fluoro_pedal = true;
    f.render(in);
    double sw = 0.0, sx = 0.0, sy = 0.0;
    for (int y = 0; y < kN; ++y) {
      for (int x = 0; x < kN; ++x) {
        const double w = f.catheter_tau()[y * kN + x];
        sw += w;
        sx += w * (x + 0.5);
        sy += w * (y + 0.5);
      }
    }
    ASSERT_GT(sw, 0.0);
    const Eigen::Vector2d centroid(sx / sw, sy / sw);
    const Eigen::Vector2d expect = f.carm().project({0.02, 0.03, -0.013}).pixel;  // band centre
    // pixel-centre sampling quantises each end of the band (and each side) to whole pixels,
    // which moves the centroid by at most half a pixel per axis; perspective adds ~0.02 px
    EXPECT_NEAR(centroid.x(), expect.x(), 0.5) << "pose " << k;
    EXPECT_NEAR(centroid.y(), expect.y(), 0.5) << "pose " << k;
    if (k > 0) {
      // the rotation moved the marker by tens of pixels, exactly as the projection says
      EXPECT_GT((expect - prev_proj).norm(), 10.0);
      EXPECT_NEAR((centroid - prev_px).x(), (expect - prev_proj).x(), 1.0);
      EXPECT_NEAR((centroid - prev_px).y(), (expect - prev_proj).y(), 1.0);
    }
    prev_px = centroid;
    prev_proj = expect;
    ++k;
  }
}

TEST(Fluoroscope, VesselsWithoutContrastAreInvisible) {
  // the full image (noise, HUD) with the vessel tree equals the image without any vessels
  FluoroParams p;
  const CatheterPose cath = catheter_in_left_branch();
  Fluoroscope with(testing::y_tree(), kN, kN, p), without(Anatomy{}, kN, kN, p);
  for (int k = 0; k < 5; ++k) {
    FrameInput in;
    in.t_s = 0.1 * k;
    in.catheter = &cath;
    in.carm = small_field(0.3, 0.1);
    in.fluoro_pedal = true;
    EXPECT_EQ(with.render(in).rgba, without.render(in).rgba) << "frame " << k;
    for (float v : with.contrast_tau()) ASSERT_EQ(v, 0.0f);
  }
}

// contrast optical depth sampled at the projected centreline of a vessel (max over samples)
double vessel_signal(const Fluoroscope& f, int v, int first, int last) {
  double best = 0.0;
  const auto& cl = f.anatomy().vessels[v].centreline_m;
  for (int i = first; i <= last; ++i) {
    const auto p = f.carm().project(cl[i]).pixel;
    const int x = static_cast<int>(p.x()), y = static_cast<int>(p.y());
    if (x < 0 || y < 0 || x >= kN || y >= kN) continue;
    best = std::max(best, static_cast<double>(f.contrast_tau()[y * kN + x]));
  }
  return best;
}

TEST(Fluoroscope, InjectionOpacifiesDownstreamVesselsOnlyThenWashesOut) {
  const Anatomy a = testing::y_tree();
  Fluoroscope f(a, kN, kN, quiet());
  CatheterPose cath;  // up the trunk, tip in the trunk at z = -0.02 (above side branch and vein)
  for (double z = -0.09; z <= -0.0199; z += 0.005) cath.nodes_m.emplace_back(0.0, 0.0, z);
  FrameInput in;
  in.catheter = &cath;
  in.carm = small_field();
  in.fluoro_pedal = true;
  in.inject = true;
  f.render(in);
  ASSERT_FALSE(f.stats().injection_refused);
  in.t_s = 0.8;  // front has long reached the branch ends (0.04 + 0.125 s)
  f.render(in);
  // visible means well above the quantum noise sigma of the default dose at this pixel size
  const double sigma = f.stats().sigma_ref;
  EXPECT_GT(vessel_signal(f, 0, 9, 11), 0.0);
  EXPECT_GT(vessel_signal(f, 1, 3, 10), 10.0 * sigma);
  EXPECT_GT(vessel_signal(f, 2, 3, 10), 10.0 * sigma);
  EXPECT_EQ(vessel_signal(f, 0, 0, 7), 0.0);  // upstream trunk
  EXPECT_EQ(vessel_signal(f, 3, 2, 8), 0.0);  // side branch
  EXPECT_EQ(vessel_signal(f, 4, 2, 8), 0.0);  // draining vessel
  // bolus ends at 1.375 s; 0.5 s time constant: after 12 s nothing is left
  in.inject = false;
  in.t_s = 14.0;
  f.render(in);
  for (float v : f.contrast_tau()) ASSERT_EQ(v, 0.0f);
  EXPECT_NEAR(f.stats().contrast_used_m3, 9.9e-6, 1e-12);
}

TEST(Fluoroscope, BranchInsideItsParentIsNotCountedTwice) {
  // aortic injection: where the left carotid's first samples lie inside the arch lumen, the
  // contrast signal is the arch's alone, as if the carotid were not there
  const Anatomy arch = synthetic_arch();
  Anatomy no_lcca = arch;
  no_lcca.vessels.erase(no_lcca.vessels.begin() + 5);
  CatheterPose cath;
  cath.nodes_m = {arch.vessels[0].centreline_m[0] + Eigen::Vector3d(0, 0, -0.01), arch.vessels[0].centreline_m[1]};
  auto render_at = [&](const Anatomy& a) {
    auto f = std::make_unique<Fluoroscope>(a, kN, kN, quiet());
    FrameInput in;
    in.catheter = &cath;
    in.carm.isocentre_m = {0.0, -0.01, 0.08};
    in.carm.field_m = 0.2;
    in.fluoro_pedal = true;
    in.inject = true;
    f->render(in);
    in.t_s = 1.0;
    f->render(in);
    return f;
  };
  const auto with = render_at(arch), without = render_at(no_lcca);
  const Eigen::Vector3d inside = arch.vessels[5].centreline_m[1];  // 6 mm up a 12-13 mm aorta
  const auto px = with->carm().project(inside).pixel;
  ASSERT_TRUE(px.x() >= 0 && px.y() >= 0 && px.x() < kN && px.y() < kN);
  const std::size_t i = static_cast<std::size_t>(px.y()) * kN + static_cast<std::size_t>(px.x());
  ASSERT_GT(without->contrast_tau()[i], 0.0f);  // the arch itself is opacified there
  EXPECT_NEAR(with->contrast_tau()[i], without->contrast_tau()[i], 1e-4);
  // further up, outside the arch, the carotid does carry contrast
  const auto up = with->carm().project(arch.vessels[5].centreline_m[5]).pixel;
  ASSERT_TRUE(up.x() >= 0 && up.y() >= 0 && up.x() < kN && up.y() < kN);
  EXPECT_GT(with->contrast_tau()[static_cast<std::size_t>(up.y()) * kN + static_cast<std::size_t>(up.x())], 0.05f);
}

TEST(Fluoroscope, QuantumNoiseScalesWithDoseAndFilterReducesIt) {
  FluoroParams p;
  p.hud = false;
  p.body.structures.clear();  // smooth water ellipse only
  auto normalised_variance = [&](double dose, double alpha, int frames) {
    FluoroParams q = p;
    q.detector_dose_nGy = dose;
    q.filter_weight = alpha;
    Fluoroscope f(Anatomy{}, kN, kN, q);
    FrameInput in;
    in.carm = small_field();
    in.fluoro_pedal = true;
    for (int k = 0; k < frames; ++k) {
      in.t_s = 0.1 * k;
      f.render(in);
    }
    const double tref = f.stats().tau_ref, sref = f.stats().sigma_ref;
    double sum = 0.0;
    int n = 0;
    for (int y = 0; y < kN; ++y) {
      for (int x = 0; x < kN; ++x) {
        const double dx = x + 0.5 - 0.5 * kN, dy = y + 0.5 - 0.5 * kN;
        if (dx * dx + dy * dy > 0.2 * kN * kN) continue;
        const double bg = f.background_tau()[y * kN + x];
        const double sigma = sref * std::exp(0.5 * (bg - tref));
        sum += std::pow((f.filtered_tau()[y * kN + x] - bg) / sigma, 2);
        ++n;
      }
    }
    return std::pair{sum / n, sref};
  };
  // one unfiltered frame: var / sigma^2 = 1 (sampling error sqrt(2/n) ~ 0.7% for n ~ 40000;
  // the sigma table rounds tau down by < 1/64, biasing variance by < 1.6%)
  const auto [v1, s1] = normalised_variance(10.0, 1.0, 1);
  const auto [v4, s4] = normalised_variance(40.0, 1.0, 1);
  EXPECT_NEAR(v1, 1.0, 0.04);
  EXPECT_NEAR(v4, 1.0, 0.04);
  EXPECT_NEAR(s1 / s4, 2.0, 1e-9);  // 4x dose -> half the noise
  // steady-state recursive filter: var ratio alpha / (2 - alpha)
  const auto [vf, sf] = normalised_variance(10.0, 0.35, 40);
  (void)sf;
  EXPECT_NEAR(vf, 0.35 / 1.65, 0.04 * 0.35 / 1.65 + 0.01);
}

TEST(Fluoroscope, LastImageHoldWithoutThePedal) {
  const Anatomy a = testing::y_tree();
  FluoroParams p;
  p.hud = false;
  Fluoroscope f(a, kN, kN, p);
  CatheterPose cath = catheter_in_left_branch();
  FrameInput in;
  in.catheter = &cath;
  in.carm = small_field();
  in.fluoro_pedal = true;
  const auto live = f.render(in).rgba;
  EXPECT_NEAR(f.stats().fluoro_time_s, 0.0, 1e-12);
  in.t_s = 0.5;
  f.render(in);
  EXPECT_NEAR(f.stats().fluoro_time_s, 0.5, 1e-12);
  const auto second = f.render(in).rgba;  // same time: noise still changes the picture
  EXPECT_NE(second, live);
  in.fluoro_pedal = false;
  for (auto& n : cath.nodes_m) n.z() += 0.01;  // the catheter moves, unseen
  in.t_s = 1.5;
  EXPECT_EQ(f.render(in).rgba, second);
  EXPECT_FALSE(f.stats().live);
  EXPECT_NEAR(f.stats().fluoro_time_s, 0.5, 1e-12);
}

TEST(Fluoroscope, RoadmapShowsVesselsWhiteOverACancelledBackground) {
  const Anatomy a = testing::y_tree();
  FluoroParams p = quiet();
  Fluoroscope f(a, kN, kN, p);
  CatheterPose cath;
  for (double z = -0.09; z <= -0.0199; z += 0.005) cath.nodes_m.emplace_back(0.0, 0.0, z);
  FrameInput in;
  in.catheter = &cath;
  in.carm = small_field();
  in.fluoro_pedal = true;
  in.inject = true;
  for (int k = 0; k <= 20; ++k) {  // through the bolus at 10 frames/s
    in.t_s = 0.1 * k;
    f.render(in);
  }
  in.inject = false;
  in.roadmap = true;
  in.t_s = 12.0;  // contrast long gone; the mask remembers it
  const Image& img = f.render(in);
  ASSERT_TRUE(f.stats().roadmap_shown);
  auto grey = [&](const Eigen::Vector3d& p_W) {
    const auto px = f.carm().project(p_W).pixel;
    return static_cast<int>(img.pixel(static_cast<int>(px.x()), static_cast<int>(px.y()))[0]);
  };
  EXPECT_GT(grey(a.vessels[1].centreline_m[6]), 160);  // opacified branch: white
  EXPECT_GT(grey(a.vessels[2].centreline_m[6]), 160);
  EXPECT_NEAR(grey({0.025, 0.0, -0.02}), 128, 1);      // background cancels
  EXPECT_NEAR(grey(a.vessels[3].centreline_m[6]), 128, 1);  // never opacified
}

TEST(Fluoroscope, MovingArmUsesACoarseBackgroundThenRefinesIt) {
  FluoroParams p = quiet();
  Fluoroscope f(Anatomy{}, kN, kN, p);
  FrameInput in;
  in.carm = small_field();
  in.fluoro_pedal = true;
  f.render(in);
  EXPECT_FALSE(f.stats().background_coarse);  // the first view is formed in full
  in.carm.lao_rad = 0.3;                       // the arm moves
  in.t_s = 0.1;
  f.render(in);
  EXPECT_TRUE(f.stats().background_coarse);
  const std::vector<float> coarse = f.background_tau();
  in.t_s = 0.2;                                // and stops
  f.render(in);
  EXPECT_TRUE(f.stats().background_rebuilt);
  EXPECT_FALSE(f.stats().background_coarse);
  Fluoroscope fresh(Anatomy{}, kN, kN, p);
  fresh.render(in);
  EXPECT_EQ(f.background_tau(), fresh.background_tau());  // refined = formed from scratch
  // bilinear from half resolution: exact on smooth tissue, off only at bone and lung edges
  double sum = 0.0;
  for (std::size_t i = 0; i < coarse.size(); ++i) sum += std::abs(coarse[i] - fresh.background_tau()[i]);
  EXPECT_LT(sum / static_cast<double>(coarse.size()), 0.01);
}

TEST(Fluoroscope, DeterministicForASeed) {
  const Anatomy a = testing::y_tree();
  const CatheterPose cath = catheter_in_left_branch();
  auto run = [&](std::uint64_t seed) {
    FluoroParams p;
    p.noise_seed = seed;
    Fluoroscope f(a, 128, 128, p);
    FrameInput in;
    in.catheter = &cath;
    in.carm = small_field(0.2, 0.1);
    in.fluoro_pedal = true;
    std::vector<std::uint8_t> last;
    for (int k = 0; k < 4; ++k) {
      in.t_s = 0.2 * k;
      in.inject = k == 1;
      last = f.render(in).rgba;
    }
    return last;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

TEST(Fluoroscope, BadFrameInputNamesTheField) {
  Fluoroscope f(testing::y_tree(), 64, 64, quiet());
  CatheterPose cath = catheter_in_left_branch();
  cath.nodes_m[3].x() = std::nan("");
  FrameInput in;
  in.catheter = &cath;
  in.carm = small_field();
  in.fluoro_pedal = true;
  try {
    f.render(in);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("catheter.nodes_m[3]"), std::string::npos) << e.what();
  }
  in.catheter = nullptr;
  in.t_s = 1.0;
  f.render(in);
  in.t_s = 0.5;
  EXPECT_THROW(f.render(in), std::invalid_argument);
  FluoroParams bad;
  bad.filter_weight = 0.0;
  EXPECT_THROW(Fluoroscope(Anatomy{}, 64, 64, bad), std::invalid_argument);
}

}  // namespace
}  // namespace cathlab::render
