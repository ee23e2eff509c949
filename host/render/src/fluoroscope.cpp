// fluoroscope — the per-frame driver: pose, contrast, dynamic tubes, compose, HUD (see header).
#include "cathlab/render/fluoroscope.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace cathlab::render {

namespace {

constexpr int kNormalTableBits = 16;
constexpr double kSigmaLutLow = -4.0;   // tau - tau_ref covered by the sigma table
constexpr double kSigmaLutStep = 1.0 / 64.0;
constexpr int kSigmaLutSize = 768;      // up to tau - tau_ref = +8

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

void validate(const FluoroParams& p) {
  auto bad = [](const char* f, const char* what) { throw std::invalid_argument(std::string("fluoro.") + f + ": " + what); };
  if (!(p.detector_dose_nGy > 0.0) || !std::isfinite(p.detector_dose_nGy)) bad("detector_dose_nGy", "must be positive");
  if (!(p.photons_per_mm2_per_nGy > 0.0) || !std::isfinite(p.photons_per_mm2_per_nGy)) bad("photons_per_mm2_per_nGy", "must be positive");
  if (!(p.filter_weight > 0.0) || !(p.filter_weight <= 1.0)) bad("filter_weight", "must be in (0, 1]");
  if (!(p.contrast_mu_per_m >= 0.0) || !std::isfinite(p.contrast_mu_per_m)) bad("contrast_mu_per_m", "must be >= 0");
  if (!(p.catheter_mu_per_m >= 0.0) || !std::isfinite(p.catheter_mu_per_m)) bad("catheter_mu_per_m", "must be >= 0");
  if (!(p.tip_marker_mu_per_m >= 0.0) || !std::isfinite(p.tip_marker_mu_per_m)) bad("tip_marker_mu_per_m", "must be >= 0");
  if (!(p.window_high > p.window_low)) bad("window_high", "must exceed window_low");
  if (!std::isfinite(p.roadmap_gain)) bad("roadmap_gain", "not finite");
  if (!(p.motion_threshold_sigma > 0.0)) bad("motion_threshold_sigma", "must be positive");
  validate(p.contrast);
}

Fluoroscope::Fluoroscope(const Anatomy& anatomy, int width_px, int height_px, FluoroParams params)
    : anatomy_(anatomy), width_(width_px), height_(height_px), params_(std::move(params)),
      contrast_(anatomy_, params_.contrast) {
  validate(params_);
  if (width_px < 8 || height_px < 8 || width_px > 8192 || height_px > 8192) {
    throw std::invalid_argument("fluoro: image size must be within 8..8192 pixels");
  }
  for (int v = 0; v < static_cast<int>(anatomy_.vessels.size()); ++v) {
    const Vessel& vs = anatomy_.vessels[v];
    const std::size_t first = lumen_.size();
    append_polyline(lumen_, vs.centreline_m, vs.radius_m, 0.0);
    for (std::size_t i = 0; i + 1 < vs.centreline_m.size(); ++i) {
      lumen_node_.push_back(contrast_.sample_index(v, static_cast<int>(i)));
    }
    // segments of a branch that lie wholly inside its parent's lumen are the parent's blood:
    // drawing them would count the junction twice (and show a branch's contrast there)
    if (vs.parent >= 0) {
      Anatomy parent_only;
      parent_only.vessels.push_back(anatomy_.vessels[vs.parent]);
      auto inside_parent = [&](const Eigen::Vector3d& p) { return locate(parent_only, p, 1.0).vessel == 0; };
      for (std::size_t k = first; k < lumen_.size(); ++k) {
        if (inside_parent(lumen_[k].a) && inside_parent(lumen_[k].b)) lumen_skip_.push_back(k);
      }
    }
  }
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  tau_bg_.assign(n, 0.0f);
  tau_cath_.assign(n, 0.0f);
  tau_con_.assign(n, 0.0f);
  filt_.assign(n, 0.0f);
  mask_.assign(n, 0.0f);
  // unit Gaussian deviates by Box-Muller from a seeded splitmix64 stream (portable, unlike
  // std::normal_distribution)
  std::uint64_t s = params_.noise_seed;
  normal_table_.resize(std::size_t{1} << kNormalTableBits);
  for (std::size_t i = 0; i < normal_table_.size(); i += 2) {
    const double u1 = (static_cast<double>(splitmix64(s) >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = static_cast<double>(splitmix64(s) >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    normal_table_[i] = static_cast<float>(r * std::cos(2.0 * M_PI * u2));
    normal_table_[i + 1] = static_cast<float>(r * std::sin(2.0 * M_PI * u2));
  }
  rng_ = static_cast<std::uint32_t>(splitmix64(s)) | 1u;
  sigma_lut_.resize(kSigmaLutSize);
  base_.resize(width_, height_);
  out_.resize(width_, height_);
}

void Fluoroscope::set_pose(const CArmPose& pose, bool coarse) {
  const bool moved = !have_pose_ || !(pose == carm_->pose());
  carm_ = std::make_unique<CArm>(pose, width_, height_);
  have_pose_ = true;
  bg_coarse_ = coarse;
  if (coarse) {
    // half resolution, bilinear up: the background is smooth at the scale of two pixels, and
    // this frame is one of a C-arm motion; the next still frame forms it at full resolution
    const int hw = width_ / 2, hh = height_ / 2;
    const CArm half(pose, hw, hh);
    coarse_.resize(static_cast<std::size_t>(hw) * hh);
    form_background(half, params_.body, coarse_.data());
    for (int y = 0; y < height_; ++y) {
      const float fy = std::clamp(0.5f * static_cast<float>(y) - 0.25f, 0.0f, static_cast<float>(hh - 1));
      const int y0 = std::min(static_cast<int>(fy), hh - 2);
      const float wy = fy - static_cast<float>(y0);
      const float* r0 = coarse_.data() + static_cast<std::size_t>(y0) * hw;
      const float* r1 = r0 + hw;
      float* out = tau_bg_.data() + static_cast<std::size_t>(y) * width_;
      for (int x = 0; x < width_; ++x) {
        const float fx = std::clamp(0.5f * static_cast<float>(x) - 0.25f, 0.0f, static_cast<float>(hw - 1));
        const int x0 = std::min(static_cast<int>(fx), hw - 2);
        const float wx = fx - static_cast<float>(x0);
        const float top = r0[x0] + wx * (r0[x0 + 1] - r0[x0]);
        const float bot = r1[x0] + wx * (r1[x0 + 1] - r1[x0]);
        out[x] = top + wy * (bot - top);
      }
    }
  } else {
    form_background(*carm_, params_.body, tau_bg_.data());
  }
  // circular field: the disc inscribed in the image
  row_x0_.resize(height_);
  row_x1_.resize(height_);
  const double cx = 0.5 * width_, cy = 0.5 * height_, rad = 0.5 * std::min(width_, height_);
  std::vector<float> inside;
  for (int y = 0; y < height_; ++y) {
    const double dy = y + 0.5 - cy;
    const double half = dy * dy < rad * rad ? std::sqrt(rad * rad - dy * dy) : -1.0;
    int x0 = half < 0.0 ? 0 : std::max(0, static_cast<int>(std::ceil(cx - half - 0.5)));
    int x1 = half < 0.0 ? 0 : std::min(width_, static_cast<int>(std::floor(cx + half - 0.5)) + 1);
    if (x1 < x0) x1 = x0;
    row_x0_[y] = x0;
    row_x1_[y] = x1;
    // every 4th pixel of every 4th row is plenty for a median
    if (y % 4 == 0) {
      for (int x = x0; x < x1; x += 4) inside.push_back(tau_bg_[static_cast<std::size_t>(y) * width_ + x]);
    }
  }
  // automatic brightness control: the detector dose refers to the median background
  std::nth_element(inside.begin(), inside.begin() + inside.size() / 2, inside.end());
  stats_.tau_ref = inside.empty() ? 0.0 : inside[inside.size() / 2];
  const double pixel_mm2 = std::pow(carm_->pixel_pitch_m() * 1e3, 2);
  const double n_ref = params_.detector_dose_nGy * params_.photons_per_mm2_per_nGy * pixel_mm2;
  stats_.sigma_ref = 1.0 / std::sqrt(n_ref);
  for (int i = 0; i < kSigmaLutSize; ++i) {
    sigma_lut_[i] = static_cast<float>(stats_.sigma_ref * std::exp(0.5 * (kSigmaLutLow + i * kSigmaLutStep)));
  }
  if (moved) {  // a new view: the filter history and the roadmap mask belong to the old one
    filt_valid_ = false;
    mask_valid_ = false;
    mask_score_ = 0.0;
  }
  stats_.background_rebuilt = true;
  stats_.background_coarse = coarse;
}

void Fluoroscope::form_dynamic(const FrameInput& in) {
  std::fill(tau_cath_.begin(), tau_cath_.end(), 0.0f);
  std::fill(tau_con_.begin(), tau_con_.end(), 0.0f);
  stats_.splat_pixels = 0;
  // contrast lumen: only segments that carry contrast are drawn
  double score = 0.0;
  std::size_t skip = 0;
  for (std::size_t k = 0; k < lumen_.size(); ++k) {
    const int i = lumen_node_[k];
    // segment k joins graph nodes i and i + 1 of the same vessel
    const double c = 0.5 * (contrast_.concentration_at(i) + contrast_.concentration_at(i + 1));
    lumen_[k].mu_per_m = c > 1e-6 ? params_.contrast_mu_per_m * c : 0.0;
    if (skip < lumen_skip_.size() && lumen_skip_[skip] == k) {
      lumen_[k].mu_per_m = 0.0;
      ++skip;
    }
    score += lumen_[k].mu_per_m * (lumen_[k].b - lumen_[k].a).norm() * lumen_[k].radius_m;
  }
  stats_.splat_pixels += splat(*carm_, lumen_, tau_con_.data());
  if (score > mask_score_ && score > 0.0) {
    mask_score_ = score;
    mask_pending_ = true;
  }
  // catheter shaft and tip marker
  if (in.catheter != nullptr) {
    const CatheterPose& c = *in.catheter;
    const int tip = c.tip < 0 ? static_cast<int>(c.nodes_m.size()) - 1 : c.tip;
    cath_.clear();
    // drop coincident nodes (a resting rod may stack them); a segment needs a direction
    std::vector<Eigen::Vector3d>& clean = scratch_pts_;
    clean.clear();
    for (int k = 0; k <= tip; ++k) {
      if (clean.empty() || (c.nodes_m[k] - clean.back()).norm() > 1e-7) clean.push_back(c.nodes_m[k]);
    }
    if (clean.size() >= 2) {
      scratch_r_.assign(clean.size(), c.outer_radius_m);
      append_polyline(cath_, clean, scratch_r_, params_.catheter_mu_per_m);
      // marker band: the last tip_marker_length of the polyline, overlaid with extra mu
      std::vector<Eigen::Vector3d>& band = scratch_band_;
      band.assign(1, clean.back());
      double left = c.tip_marker_length_m;
      for (int k = static_cast<int>(clean.size()) - 2; k >= 0 && left > 0.0; --k) {
        const double len = (clean[k + 1] - clean[k]).norm();
        if (len >= left) {
          band.push_back(clean[k + 1] + (clean[k] - clean[k + 1]) * (left / len));
          left = 0.0;
        } else {
          band.push_back(clean[k]);
          left -= len;
        }
      }
      std::reverse(band.begin(), band.end());
      if (band.size() >= 2 && c.tip_marker_length_m > 0.0) {
        scratch_r_.assign(band.size(), c.outer_radius_m);
        append_polyline(cath_, band, scratch_r_, params_.tip_marker_mu_per_m);
      }
      stats_.splat_pixels += splat(*carm_, cath_, tau_cath_.data());
    }
  }
}

void Fluoroscope::compose(bool roadmap) {
  const float alpha = filt_valid_ ? static_cast<float>(params_.filter_weight) : 1.0f;
  const float tau_ref = static_cast<float>(stats_.tau_ref);
  const float lut_lo = static_cast<float>(kSigmaLutLow), lut_scale = static_cast<float>(1.0 / kSigmaLutStep);
  const float w_lo = static_cast<float>(params_.window_low), w_hi = static_cast<float>(params_.window_high);
  const float g_scale = 255.0f / (w_hi - w_lo);
  const float rm_gain = static_cast<float>(params_.roadmap_gain);
  const bool noise = params_.noise;
  const float motion_k = static_cast<float>(params_.motion_threshold_sigma);
  const float motion_floor = 0.02f;  // keeps the noise-free case (sigma -> 0) filtering
  const std::uint32_t table_mask = (1u << kNormalTableBits) - 1u;
  std::uint32_t rng = rng_;
  const std::size_t W = static_cast<std::size_t>(width_);
  for (int y = 0; y < height_; ++y) {
    const int x0 = row_x0_[y], x1 = row_x1_[y];
    std::uint8_t* out = base_.rgba.data() + y * W * 4;
    std::memset(out, 0, static_cast<std::size_t>(x0) * 4);
    std::memset(out + static_cast<std::size_t>(x1) * 4, 0, (W - x1) * 4);
    for (int x = 0; x < x0; ++x) out[4 * x + 3] = 255;
    for (int x = x1; x < width_; ++x) out[4 * x + 3] = 255;
    const std::size_t row = y * W;
    for (int x = x0; x < x1; ++x) {
      const std::size_t i = row + x;
      float tau = tau_bg_[i] + tau_cath_[i] + tau_con_[i];
      const float rel = std::clamp((tau - tau_ref - lut_lo) * lut_scale, 0.0f, static_cast<float>(kSigmaLutSize - 1));
      const float sigma = sigma_lut_[static_cast<int>(rel)];
      if (noise) {
        rng ^= rng << 13;
        rng ^= rng >> 17;
        rng ^= rng << 5;
        tau += sigma * normal_table_[(rng >> 8) & table_mask];
      }
      // motion-adaptive: a change far beyond the noise is motion, shown at once (no lag trail)
      const float diff = tau - filt_[i];
      const float a = std::abs(diff) > motion_k * sigma + motion_floor ? 1.0f : alpha;
      const float f = filt_[i] + a * diff;
      filt_[i] = f;
      float g = roadmap ? 128.0f - rm_gain * (f - mask_[i]) : (w_hi - (f - tau_ref)) * g_scale;
      g = std::clamp(g, 0.0f, 255.0f);
      const std::uint8_t gv = static_cast<std::uint8_t>(g + 0.5f);
      out[4 * x] = gv;
      out[4 * x + 1] = gv;
      out[4 * x + 2] = gv;
      out[4 * x + 3] = 255;
    }
  }
  rng_ = rng;
  filt_valid_ = true;
}

const Image& Fluoroscope::render(const FrameInput& in) {
  if (!std::isfinite(in.t_s)) throw std::invalid_argument("frame.t_s: not finite");
  if (started_ && in.t_s < t_prev_) throw std::invalid_argument("frame.t_s: went backwards");
  if (in.catheter != nullptr) validate(*in.catheter);
  const double dt = started_ ? in.t_s - t_prev_ : 0.0;
  started_ = true;
  t_prev_ = in.t_s;
  ++stats_.frame;
  stats_.background_rebuilt = false;
  stats_.background_coarse = bg_coarse_;
  stats_.injection_refused = false;
  if (!have_pose_ || !(in.carm == carm_->pose())) {
    // the first view is formed in full; later changes are C-arm motion
    const bool coarse = have_pose_ && params_.coarse_background_while_moving && width_ % 2 == 0 &&
                        height_ % 2 == 0 && width_ >= 64 && height_ >= 64;
    set_pose(in.carm, coarse);
  } else if (bg_coarse_ && in.fluoro_pedal) {
    set_pose(in.carm, false);  // the arm has stopped: refine the background
  }

  // contrast key: a rising edge starts a bolus at the tip, a falling edge ends it early
  if (in.inject && !inject_prev_) {
    bool ok = false;
    if (in.catheter != nullptr) {
      const auto& c = *in.catheter;
      const int tip = c.tip < 0 ? static_cast<int>(c.nodes_m.size()) - 1 : c.tip;
      ok = contrast_.start_injection(in.t_s, c.nodes_m[tip]);
    }
    stats_.injection_refused = !ok;
    if (ok) mask_score_ = 0.0;  // a new bolus makes a new roadmap mask
  } else if (!in.inject && inject_prev_) {
    contrast_.stop_injection(in.t_s);
  }
  inject_prev_ = in.inject;
  contrast_.update(in.t_s);
  stats_.injecting = contrast_.injecting(in.t_s);
  stats_.contrast_used_m3 = contrast_.volume_used_m3(in.t_s);
  stats_.max_concentration = contrast_.max_concentration();

  stats_.live = in.fluoro_pedal;
  if (in.fluoro_pedal) {
    stats_.fluoro_time_s += dt;
    mask_pending_ = false;
    form_dynamic(in);
    stats_.roadmap_shown = in.roadmap && mask_valid_;
    compose(stats_.roadmap_shown);
    if (mask_pending_) {  // this exposure is the most opacified of the bolus so far
      mask_ = filt_;
      mask_valid_ = true;
    }
  }
  out_.rgba = base_.rgba;
  if (params_.hud) {
    HudState h;
    h.fluoro_time_s = stats_.fluoro_time_s;
    h.contrast_used_m3 = stats_.contrast_used_m3;
    h.inserted_length_m = in.inserted_length_m;
    h.tip_wall_force_n = in.tip_wall_force_n;
    h.tip_force_warning_n = params_.tip_force_warning_n;
    h.link = in.link;
    h.rig_fault = in.rig_fault;
    h.live = in.fluoro_pedal;
    h.roadmap = stats_.roadmap_shown && in.fluoro_pedal;
    h.injecting = stats_.injecting;
    h.lao_rad = in.carm.lao_rad;
    h.cranial_rad = in.carm.cranial_rad;
    h.field_m = in.carm.field_m;
    draw_hud(out_, h);
  }
  return out_;
}

}  // namespace cathlab::render
