#include "mantis_fusion/mrf.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace mantis_fusion {

// Why matrix-free CG rather than an assembled Eigen::SparseMatrix: the system matrix is a fixed
// 13-point stencil (second differences squared) plus a block-constant data term whose coefficients
// change at every reweighting. Assembling and factoring-free solving a 1.5 M-unknown sparse matrix
// each outer iteration would cost several CG iterations' worth of time and ~20x the memory traffic of
// applying the stencil directly on the image rows, which also parallelises trivially over rows.

void MrfParams::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0.0)) {
      throw std::invalid_argument(std::string("MrfParams.") + name + " must be positive and finite, got " +
                                  std::to_string(v));
    }
  };
  positive(smoothness_weight, "smoothness_weight");
  if (!(smoothness_scale_exponent >= 0.0 && smoothness_scale_exponent <= 4.0)) {
    throw std::invalid_argument("MrfParams.smoothness_scale_exponent must be in [0, 4], got " +
                                std::to_string(smoothness_scale_exponent));
  }
  if (!(std::isfinite(noise_sigma) && noise_sigma >= 0.0)) {
    throw std::invalid_argument("MrfParams.noise_sigma must be >= 0 (0 = estimate), got " +
                                std::to_string(noise_sigma));
  }
  positive(data_huber, "data_huber");
  positive(smooth_huber, "smooth_huber");
  positive(edge_sigma, "edge_sigma");
  if (!(std::isfinite(first_order_weight) && first_order_weight >= 0.0)) {
    throw std::invalid_argument("MrfParams.first_order_weight must be >= 0 (0 = none), got " +
                                std::to_string(first_order_weight));
  }
  if (!(first_order_scale_exponent >= 0.0 && first_order_scale_exponent <= 4.0)) {
    throw std::invalid_argument("MrfParams.first_order_scale_exponent must be in [0, 4], got " +
                                std::to_string(first_order_scale_exponent));
  }
  positive(first_order_huber, "first_order_huber");
  if (!(guide_blur_sigma >= 0.0 && std::isfinite(guide_blur_sigma))) {
    throw std::invalid_argument("MrfParams.guide_blur_sigma must be >= 0");
  }
  if (!(min_edge_weight > 0.0 && min_edge_weight <= 1.0)) {
    throw std::invalid_argument("MrfParams.min_edge_weight must be in (0, 1], got " + std::to_string(min_edge_weight));
  }
  positive(tgv_alpha1, "tgv_alpha1");
  positive(tgv_alpha0, "tgv_alpha0");
  positive(tgv_huber, "tgv_huber");
  positive(tgv_step_ratio, "tgv_step_ratio");
  positive(tgv_data_weight, "tgv_data_weight");
  if (!(tgv_data_scale_exponent >= -4.0 && tgv_data_scale_exponent <= 4.0)) {
    throw std::invalid_argument("MrfParams.tgv_data_scale_exponent must be in [-4, 4], got " +
                                std::to_string(tgv_data_scale_exponent));
  }
  if (!(std::isfinite(tgv_tensor_beta) && tgv_tensor_beta >= 0.0)) {
    throw std::invalid_argument("MrfParams.tgv_tensor_beta must be >= 0, got " + std::to_string(tgv_tensor_beta));
  }
  positive(tgv_tensor_gamma, "tgv_tensor_gamma");
  if (!(tgv_tensor_min > 0.0 && tgv_tensor_min <= 1.0)) {
    throw std::invalid_argument("MrfParams.tgv_tensor_min must be in (0, 1], got " + std::to_string(tgv_tensor_min));
  }
  if (model != Model::kSecondOrderIrls && model != Model::kAnisotropicTgv) {
    throw std::invalid_argument("MrfParams.model is not a known MrfParams::Model");
  }
  if (tgv_warm_start_iterations < 0) {
    throw std::invalid_argument("MrfParams.tgv_warm_start_iterations must be >= 0");
  }
  if (tgv_iterations_per_check < 1) {
    throw std::invalid_argument("MrfParams.tgv_iterations_per_check must be >= 1");
  }
  if (cg_iterations_per_reweight < 1) {
    throw std::invalid_argument("MrfParams.cg_iterations_per_reweight must be >= 1");
  }
  if (coarse_outer_iterations < 0) {
    throw std::invalid_argument("MrfParams.coarse_outer_iterations must be >= 0");
  }
  if (!(convergence_tolerance >= 0.0)) {
    throw std::invalid_argument("MrfParams.convergence_tolerance must be >= 0");
  }
  if (threads < 0) {
    throw std::invalid_argument("MrfParams.threads must be >= 0 (0 = OpenMP default)");
  }
}

namespace {

using Clock = std::chrono::steady_clock;

inline double huber(double r, double delta) {
  const double a = std::abs(r);
  return a <= delta ? 0.5 * r * r : delta * (a - 0.5 * delta);
}
inline float huber_weight(float r, float delta) {
  const float a = std::abs(r);
  return a <= delta ? 1.0f : delta / a;
}

/// One raster of the coarse-to-fine pyramid. Block size k: each measurement covers k x k pixels.
struct Level {
  int w = 0, h = 0, k = 1;
  std::vector<float> eh, ev;      // lambda_l * edge weight of the horizontal / vertical second difference
  std::vector<float> ah, av;      // eh, ev times the current Huber IRLS weight
  std::vector<float> fh, fv;      // lambda_1 * edge weight of the first difference to x+1 / y+1 (optional term)
  std::vector<float> gh, gv;      // fh, fv times the current Huber IRLS weight
  std::vector<float> ad;          // per measurement: confidence times Huber IRLS weight
  std::vector<float> b, inv_diag; // right-hand side and Jacobi preconditioner of the current quadratic
  std::vector<float> x;           // iterate
  cv::Mat guide;                  // guide at this level's raster, CV_32FC(channels)
  std::vector<float> r, z, p, q, sh, sv, m, x_prev;  // CG and stencil scratch
};

/// Fills NaN entries of a CV_32FC1 image by push-pull interpolation (average of valid values over a
/// pyramid, pulled back bilinearly). An image with no valid value is filled with `fallback`.
cv::Mat fill_missing(const cv::Mat& src, float fallback) {
  cv::Mat valid = (src == src);  // false at NaN
  if (cv::countNonZero(valid) == src.rows * src.cols) return src.clone();
  if (cv::countNonZero(valid) == 0) return cv::Mat(src.size(), CV_32FC1, cv::Scalar(fallback));
  const int cw = (src.cols + 1) / 2, chh = (src.rows + 1) / 2;
  cv::Mat coarse(chh, cw, CV_32FC1);
  for (int y = 0; y < chh; ++y) {
    for (int x = 0; x < cw; ++x) {
      double s = 0.0;
      int n = 0;
      for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
          const int yy = 2 * y + dy, xx = 2 * x + dx;
          if (yy >= src.rows || xx >= src.cols) continue;
          const float v = src.at<float>(yy, xx);
          if (v == v) {
            s += v;
            ++n;
          }
        }
      }
      coarse.at<float>(y, x) = n > 0 ? static_cast<float>(s / n) : std::numeric_limits<float>::quiet_NaN();
    }
  }
  cv::Mat coarse_filled = fill_missing(coarse, fallback);
  cv::Mat up;
  cv::resize(coarse_filled, up, cv::Size(cw * 2, chh * 2), 0, 0, cv::INTER_LINEAR);
  cv::Mat out = src.clone();
  for (int y = 0; y < src.rows; ++y) {
    for (int x = 0; x < src.cols; ++x) {
      float& v = out.at<float>(y, x);
      if (v != v) v = up.at<float>(y, x);
    }
  }
  return out;
}

/// Robust noise estimate: second differences of pure noise have variance 6 sigma^2.
double estimate_noise_sigma(const cv::Mat& z) {
  std::vector<float> d;
  d.reserve(static_cast<size_t>(z.rows) * z.cols * 2);
  for (int y = 0; y < z.rows; ++y) {
    for (int x = 0; x < z.cols; ++x) {
      const float c = z.at<float>(y, x);
      if (c != c) continue;
      if (x > 0 && x + 1 < z.cols) {
        const float l = z.at<float>(y, x - 1), r = z.at<float>(y, x + 1);
        if (l == l && r == r) d.push_back(std::abs(l - 2 * c + r));
      }
      if (y > 0 && y + 1 < z.rows) {
        const float u = z.at<float>(y - 1, x), dn = z.at<float>(y + 1, x);
        if (u == u && dn == dn) d.push_back(std::abs(u - 2 * c + dn));
      }
    }
  }
  if (d.size() < 16) return 0.0;
  auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return 1.4826 * static_cast<double>(*mid) / std::sqrt(6.0);
}

}  // namespace

struct MrfSolver::Impl {
  MrfParams params;
  int scale = 1;
  int wd = 0, hd = 0;           // measurement raster
  std::vector<float> zdat;      // measurements (0 where missing)
  std::vector<float> conf;      // confidence (0 where missing)
  cv::Mat depth_in;             // measurements as given (for initialisation)
  std::vector<Level> levels;    // levels[0] = full scale, back() = coarsest
  double sigma = 1.0;
  float delta_d = 1.0f, delta_s = 1.0f, delta_1 = 1.0f;
  bool first_order = false;     // the optional first-difference term is on
  int nthreads = 1;
  bool initialised = false;
  bool converged = false;
  double energy_now = 0.0;
  long cg_total = 0;
  long outer_total = 0;
  double seconds_total = 0.0;
  std::vector<MrfTrace> traces;
  cv::Mat guide_filtered;       // full-scale guide after the edge-preserving filter (CV_32FC(ch))

  /// State of the kAnisotropicTgv model's primal-dual solver (full scale only), in input depth units
  /// (the dimensionless weights of mrf.hpp converted: alpha / sigma, eps * sigma, lambda / sigma^2).
  struct Tgv {
    std::vector<float> v1, v2;            // slope field w
    std::vector<float> ub, vb1, vb2;      // over-relaxed primal iterates
    std::vector<float> p1, p2;            // dual of S (grad u - w)
    std::vector<float> q1, q2, q3, q4;    // dual of grad w: (d/dx w1, d/dy w1, d/dx w2, d/dy w2)
    std::vector<float> s1, s2;            // S p
    std::vector<float> a, b, c;           // S = [a b; b c] per pixel
    std::vector<float> tau_u, tau_v1, tau_v2, sig_p1, sig_p2;  // diagonal preconditioners
    std::vector<float> den_p1, den_p2;    // 1 / (1 + sig_p eps / alpha_1): Huber shrinkage of the dual
    std::vector<float> lam;               // per measurement: data weight (0 = none)
    std::vector<float> block_a;           // per measurement: sum of tau_u over the block / k^4
    float alpha1 = 1.0f, alpha0 = 1.0f, eps = 1.0f, delta = 1.0f;
    float sq = 0.5f;                      // dual step of grad w: 1 / (2 theta) (two entries per row of the operator)
  } tgv;
  bool use_tgv = false;

  /// Builds the anisotropic tensor, the preconditioners and the data weights of the TGV model.
  void tgv_build() {
    const Level& lv = levels[0];
    const int w = lv.w, h = lv.h, ch = guide_filtered.channels();
    const size_t n = static_cast<size_t>(w) * h;
    Tgv& t = tgv;
    t.a.assign(n, 1.0f);
    t.b.assign(n, 0.0f);
    t.c.assign(n, 1.0f);
    // Di Zenzo colour structure tensor of forward differences (located like the forward differences of u).
    cv::Mat jxx(h, w, CV_32F, cv::Scalar(0)), jxy(h, w, CV_32F, cv::Scalar(0)), jyy(h, w, CV_32F, cv::Scalar(0));
    const float inv255 = 1.0f / 255.0f;
    for (int y = 0; y < h; ++y) {
      const float* r = guide_filtered.ptr<float>(y);
      const float* rd = guide_filtered.ptr<float>(std::min(y + 1, h - 1));
      for (int x = 0; x < w; ++x) {
        const int xr = std::min(x + 1, w - 1);
        float sxx = 0.0f, sxy = 0.0f, syy = 0.0f;
        for (int k = 0; k < ch; ++k) {
          const float gx = (r[xr * ch + k] - r[x * ch + k]) * inv255;
          const float gy = (rd[x * ch + k] - r[x * ch + k]) * inv255;
          sxx += gx * gx;
          sxy += gx * gy;
          syy += gy * gy;
        }
        jxx.at<float>(y, x) = sxx;
        jxy.at<float>(y, x) = sxy;
        jyy.at<float>(y, x) = syy;
      }
    }
    const float beta = static_cast<float>(params.tgv_tensor_beta), gamma = static_cast<float>(params.tgv_tensor_gamma);
    const float smin = static_cast<float>(params.tgv_tensor_min);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const size_t i = static_cast<size_t>(y) * w + x;
        const float xx = jxx.at<float>(y, x), xy = jxy.at<float>(y, x), yy = jyy.at<float>(y, x);
        const float disc = std::sqrt((xx - yy) * (xx - yy) + 4.0f * xy * xy);
        const float lmax = 0.5f * (xx + yy + disc);
        if (!(lmax > 0.0f)) continue;
        const float mag = std::sqrt(lmax);
        const float sw = std::max(smin, std::exp(-beta * std::pow(mag, gamma)));
        const float th = 0.5f * std::atan2(2.0f * xy, xx - yy);
        const float nx = std::cos(th), ny = std::sin(th);
        t.a[i] = sw * nx * nx + ny * ny;
        t.b[i] = (sw - 1.0f) * nx * ny;
        t.c[i] = sw * ny * ny + nx * nx;
      }
    }
    // Diagonal preconditioning (Pock & Chambolle 2011, alpha = 1): tau_j = 1 / sum_i |K_ij|,
    // sigma_i = 1 / sum_j |K_ij| (upper bounds of the sums, which keeps convergence).
    t.tau_u.assign(n, 0.0f);
    t.tau_v1.assign(n, 0.0f);
    t.tau_v2.assign(n, 0.0f);
    t.sig_p1.assign(n, 0.0f);
    t.sig_p2.assign(n, 0.0f);
    // Primal steps times theta, dual steps divided by it (a rescaling of the dual variables, which keeps
    // the preconditioned operator norm <= 1): balances primal values (depth, ~sigma) against the duals (~alpha / sigma).
    const float theta = static_cast<float>(params.tgv_step_ratio * sigma * sigma);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const size_t i = static_cast<size_t>(y) * w + x;
        const float aa = std::abs(t.a[i]), bb = std::abs(t.b[i]), cc = std::abs(t.c[i]);
        float cu = aa + 2.0f * bb + cc;
        if (x > 0) cu += std::abs(t.a[i - 1]) + std::abs(t.b[i - 1]);
        if (y > 0) cu += std::abs(t.b[i - w]) + std::abs(t.c[i - w]);
        t.tau_u[i] = theta / cu;
        t.tau_v1[i] = theta / (aa + bb + 4.0f);
        t.tau_v2[i] = theta / (bb + cc + 4.0f);
        // One dual step for both components: the projection onto the alpha_1 ball is the proximal map
        // only in a metric that is uniform over the pair.
        t.sig_p1[i] = 1.0f / (theta * 3.0f * std::max(aa + bb, bb + cc));
        t.sig_p2[i] = t.sig_p1[i];
      }
    }
    const int k = lv.k;
    const double sg = sigma;
    t.alpha1 = static_cast<float>(params.tgv_alpha1 / sg);
    t.alpha0 = static_cast<float>(params.tgv_alpha0 / sg);
    t.eps = static_cast<float>(params.tgv_huber * sg);
    t.delta = static_cast<float>(params.data_huber * sg);
    t.den_p1.resize(n);
    t.den_p2.resize(n);
    t.sq = static_cast<float>(0.5 / theta);
    for (size_t i = 0; i < n; ++i) {
      t.den_p1[i] = 1.0f / (1.0f + t.sig_p1[i] * t.eps / t.alpha1);
      t.den_p2[i] = 1.0f / (1.0f + t.sig_p2[i] * t.eps / t.alpha1);
    }
    const double lam = params.tgv_data_weight * std::pow(static_cast<double>(k), params.tgv_data_scale_exponent) /
                       (sg * sg);
    t.lam.assign(static_cast<size_t>(wd) * hd, 0.0f);
    t.block_a.assign(static_cast<size_t>(wd) * hd, 0.0f);
    const double k4 = static_cast<double>(k) * k * k * k;
    for (int j = 0; j < hd; ++j) {
      for (int i = 0; i < wd; ++i) {
        const size_t m = static_cast<size_t>(j) * wd + i;
        t.lam[m] = static_cast<float>(lam * conf[m]);
        double sum = 0.0;
        for (int dy = 0; dy < k; ++dy) {
          for (int dx = 0; dx < k; ++dx) sum += t.tau_u[static_cast<size_t>(j * k + dy) * w + i * k + dx];
        }
        t.block_a[m] = static_cast<float>(sum / k4);
      }
    }
  }

  /// Starts the primal-dual iteration at u = levels[0].x, w = grad u, zero duals.
  void tgv_start() {
    Level& lv = levels[0];
    const int w = lv.w, h = lv.h;
    const size_t n = static_cast<size_t>(w) * h;
    Tgv& t = tgv;
    const float* u = lv.x.data();
    t.v1.assign(n, 0.0f);
    t.v2.assign(n, 0.0f);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const size_t i = static_cast<size_t>(y) * w + x;
        if (x + 1 < w) t.v1[i] = u[i + 1] - u[i];
        if (y + 1 < h) t.v2[i] = u[i + w] - u[i];
      }
    }
    t.ub = lv.x;
    t.vb1 = t.v1;
    t.vb2 = t.v2;
    for (auto* v : {&t.p1, &t.p2, &t.q1, &t.q2, &t.q3, &t.q4, &t.s1, &t.s2}) v->assign(n, 0.0f);
  }

  /// One preconditioned primal-dual iteration (dual ascent at the over-relaxed point, primal descent
  /// with the exact proximal map of the block-mean data term, over-relaxation). Loops are split into
  /// interior and border parts so that the interior is branch-free.
  void tgv_iterate() {
    Level& lv = levels[0];
    const int w = lv.w, h = lv.h, k = lv.k;
    Tgv& t = tgv;
    const float a1 = t.alpha1, a0 = t.alpha0;
    const float sq = t.sq;
    const float sq_den = 1.0f / (1.0f + sq * t.eps / a0);
    // Dual step.
#pragma omp parallel for num_threads(nthreads) schedule(static)
    for (int y = 0; y < h; ++y) {
      const size_t o = static_cast<size_t>(y) * w;
      const bool down = y + 1 < h;
      const float* ub = t.ub.data() + o;
      const float* ubd = down ? ub + w : ub;  // last row: forward difference zero
      const float* vb1 = t.vb1.data() + o;
      const float* vb2 = t.vb2.data() + o;
      const float* vb1d = down ? vb1 + w : vb1;
      const float* vb2d = down ? vb2 + w : vb2;
      const float* A = t.a.data() + o;
      const float* B = t.b.data() + o;
      const float* C = t.c.data() + o;
      const float* sp1 = t.sig_p1.data() + o;
      const float* sp2 = t.sig_p2.data() + o;
      const float* dn1 = t.den_p1.data() + o;
      const float* dn2 = t.den_p2.data() + o;
      float* P1 = t.p1.data() + o;
      float* P2 = t.p2.data() + o;
      float* S1 = t.s1.data() + o;
      float* S2 = t.s2.data() + o;
      float* Q1 = t.q1.data() + o;
      float* Q2 = t.q2.data() + o;
      float* Q3 = t.q3.data() + o;
      float* Q4 = t.q4.data() + o;
      auto pixel = [&](int x, int xr) {  // xr = x + 1, or x at the last column (forward difference zero)
        const float gx = ub[xr] - ub[x];
        const float gy = ubd[x] - ub[x];
        const float d1 = gx - vb1[x], d2 = gy - vb2[x];
        const float ka = A[x] * d1 + B[x] * d2, kb = B[x] * d1 + C[x] * d2;
        float p1 = (P1[x] + sp1[x] * ka) * dn1[x];
        float p2 = (P2[x] + sp2[x] * kb) * dn2[x];
        const float fp = a1 / std::max(std::sqrt(p1 * p1 + p2 * p2), a1);
        p1 *= fp;
        p2 *= fp;
        P1[x] = p1;
        P2[x] = p2;
        S1[x] = A[x] * p1 + B[x] * p2;
        S2[x] = B[x] * p1 + C[x] * p2;
        float g1 = (Q1[x] + sq * (vb1[xr] - vb1[x])) * sq_den;
        float g2 = (Q2[x] + sq * (vb1d[x] - vb1[x])) * sq_den;
        float g3 = (Q3[x] + sq * (vb2[xr] - vb2[x])) * sq_den;
        float g4 = (Q4[x] + sq * (vb2d[x] - vb2[x])) * sq_den;
        const float fq = a0 / std::max(std::sqrt(g1 * g1 + g2 * g2 + g3 * g3 + g4 * g4), a0);
        Q1[x] = g1 * fq;
        Q2[x] = g2 * fq;
        Q3[x] = g3 * fq;
        Q4[x] = g4 * fq;
      };
      for (int x = 0; x + 1 < w; ++x) pixel(x, x + 1);
      pixel(w - 1, w - 1);
    }
    // Primal step, one block row of measurements at a time (the data prox needs block sums).
    float* u = lv.x.data();
    const double inv_k2 = 1.0 / (static_cast<double>(k) * k);
    const std::vector<float> zero_row(static_cast<size_t>(w), 0.0f);
#pragma omp parallel for num_threads(nthreads) schedule(static)
    for (int jr = 0; jr < hd; ++jr) {
      std::vector<double> bsum(static_cast<size_t>(wd), 0.0);
      for (int y = jr * k; y < (jr + 1) * k; ++y) {
        const size_t o = static_cast<size_t>(y) * w;
        const bool down = y + 1 < h, up = y > 0;
        // Adjoint of the forward differences: the last column's x- and last row's y-difference are zero.
        const float* S1 = t.s1.data() + o;
        const float* S2 = t.s2.data() + o;
        const float* S2u = up ? S2 - w : zero_row.data();
        const float* Q1 = t.q1.data() + o;
        const float* Q2 = t.q2.data() + o;
        const float* Q3 = t.q3.data() + o;
        const float* Q4 = t.q4.data() + o;
        const float* Q2u = up ? Q2 - w : zero_row.data();
        const float* Q4u = up ? Q4 - w : zero_row.data();
        const float* P1 = t.p1.data() + o;
        const float* P2 = t.p2.data() + o;
        const float* A = t.a.data() + o;
        const float* B = t.b.data() + o;
        const float* C = t.c.data() + o;
        const float* tu = t.tau_u.data() + o;
        const float* tv1 = t.tau_v1.data() + o;
        const float* tv2 = t.tau_v2.data() + o;
        float* U = u + o;
        float* UB = t.ub.data() + o;
        float* V1 = t.v1.data() + o;
        float* V2 = t.v2.data() + o;
        float* VB1 = t.vb1.data() + o;
        float* VB2 = t.vb2.data() + o;
        const float ydown = down ? 1.0f : 0.0f;  // mask of this row's own y-difference terms
        auto pixel = [&](int x, float s1l, float q1l, float q3l, float xright) {
          const float ds = xright * S1[x] - s1l + ydown * S2[x] - S2u[x];
          const float dq1 = xright * Q1[x] - q1l + ydown * Q2[x] - Q2u[x];
          const float dq2 = xright * Q3[x] - q3l + ydown * Q4[x] - Q4u[x];
          UB[x] = U[x] + tu[x] * ds;  // temporary: the gradient step, before the data prox
          const float v1n = V1[x] + tv1[x] * (A[x] * P1[x] + B[x] * P2[x] + dq1);
          const float v2n = V2[x] + tv2[x] * (B[x] * P1[x] + C[x] * P2[x] + dq2);
          VB1[x] = 2.0f * v1n - V1[x];
          VB2[x] = 2.0f * v2n - V2[x];
          V1[x] = v1n;
          V2[x] = v2n;
        };
        pixel(0, 0.0f, 0.0f, 0.0f, w > 1 ? 1.0f : 0.0f);
        for (int x = 1; x + 1 < w; ++x) pixel(x, S1[x - 1], Q1[x - 1], Q3[x - 1], 1.0f);
        if (w > 1) pixel(w - 1, S1[w - 2], Q1[w - 2], Q3[w - 2], 0.0f);
        for (int jc = 0; jc < wd; ++jc) {
          float acc = 0.0f;
          for (int dx = 0; dx < k; ++dx) acc += UB[jc * k + dx];
          bsum[static_cast<size_t>(jc)] += acc;
        }
      }
      // Exact prox of lambda H_delta(mean_B u - z) in the metric diag(1/tau): u_i -= tau_i g / k^2 with
      // g = lambda H'(m' - z) and m' = m - A g, A = sum_B tau / k^4.
      std::vector<float> gk(static_cast<size_t>(wd), 0.0f);
      for (int jc = 0; jc < wd; ++jc) {
        const size_t m = static_cast<size_t>(jr) * wd + jc;
        const float lam = t.lam[m];
        if (lam <= 0.0f) continue;
        const double r = bsum[static_cast<size_t>(jc)] * inv_k2 - zdat[m];
        const double al = static_cast<double>(t.block_a[m]) * lam;
        const double rn = r / (1.0 + al);
        const double g = std::abs(rn) <= t.delta ? lam * rn : lam * (r > 0.0 ? t.delta : -t.delta);
        gk[static_cast<size_t>(jc)] = static_cast<float>(g * inv_k2);
      }
      for (int y = jr * k; y < (jr + 1) * k; ++y) {
        const size_t o = static_cast<size_t>(y) * w;
        float* U = u + o;
        float* UB = t.ub.data() + o;
        const float* tu = t.tau_u.data() + o;
        for (int jc = 0; jc < wd; ++jc) {
          const float g = gk[static_cast<size_t>(jc)];
          for (int x = jc * k; x < (jc + 1) * k; ++x) {
            const float un = UB[x] - tu[x] * g;
            UB[x] = 2.0f * un - U[x];
            U[x] = un;
          }
        }
      }
    }
  }

  /// TGV energy of (u, current slope field), in the dimensionless units of mrf.hpp.
  double tgv_energy(const float* u) const {
    const Level& lv = levels[0];
    const int w = lv.w, h = lv.h;
    const Tgv& t = tgv;
    const double eps = t.eps;
    auto hub = [eps](double r) { return r <= eps ? 0.5 * r * r / eps : r - 0.5 * eps; };
    double e = 0.0;
#pragma omp parallel for num_threads(nthreads) schedule(static) reduction(+ : e)
    for (int y = 0; y < h; ++y) {
      const size_t o = static_cast<size_t>(y) * w;
      double acc = 0.0;
      for (int x = 0; x < w; ++x) {
        const size_t i = o + x;
        const bool right = x + 1 < w, down = y + 1 < h;
        const double gx = right ? u[i + 1] - u[i] : 0.0, gy = down ? u[i + w] - u[i] : 0.0;
        const double d1 = gx - t.v1[i], d2 = gy - t.v2[i];
        const double ka = t.a[i] * d1 + t.b[i] * d2, kb = t.b[i] * d1 + t.c[i] * d2;
        acc += t.alpha1 * hub(std::sqrt(ka * ka + kb * kb));
        const double g1 = right ? t.v1[i + 1] - t.v1[i] : 0.0, g2 = down ? t.v1[i + w] - t.v1[i] : 0.0;
        const double g3 = right ? t.v2[i + 1] - t.v2[i] : 0.0, g4 = down ? t.v2[i + w] - t.v2[i] : 0.0;
        acc += t.alpha0 * hub(std::sqrt(g1 * g1 + g2 * g2 + g3 * g3 + g4 * g4));
      }
      e += acc;
    }
    std::vector<float> m(static_cast<size_t>(wd) * hd);
    block_means(lv, u, m.data());
    for (size_t j = 0; j < m.size(); ++j) {
      if (t.lam[j] > 0.0f) e += t.lam[j] * huber(static_cast<double>(m[j]) - zdat[j], t.delta);
    }
    return e;
  }

  // Budget bookkeeping for the current call.
  Clock::time_point call_start;
  double call_seconds_limit = 0.0;
  long call_cg_left = 0;
  double seconds_before_call = 0.0;

  bool out_of_budget() const {
    if (call_cg_left <= 0) return true;
    const double el = std::chrono::duration<double>(Clock::now() - call_start).count();
    return el >= call_seconds_limit;
  }
  double elapsed_total() const {
    return seconds_before_call + std::chrono::duration<double>(Clock::now() - call_start).count();
  }

  void build_levels(const cv::Mat& guide) {
    std::vector<int> ks{scale};
    while (ks.back() > 1 && ks.back() % 2 == 0) ks.push_back(ks.back() / 2);
    if (ks.back() != 1) ks.push_back(1);
    levels.resize(ks.size());
    cv::Mat guide_f;
    guide.convertTo(guide_f, CV_32F);
    for (size_t l = 0; l < ks.size(); ++l) {
      Level& lv = levels[l];
      lv.k = ks[l];
      lv.w = wd * lv.k;
      lv.h = hd * lv.k;
      cv::Mat g;
      if (l == 0) {
        g = guide_f;
      } else {
        cv::resize(guide_f, g, cv::Size(lv.w, lv.h), 0, 0, cv::INTER_AREA);
      }
      lv.guide = g;
      if (params.guide_blur_sigma > 0.0) {
        // Edge-preserving smoothing (bilateral): removes fine texture, keeps strong colour edges.
        cv::Mat blurred;  // a new buffer: g is shared with lv.guide (used unfiltered for upsampling)
        cv::bilateralFilter(g, blurred, -1, 2.0 * params.edge_sigma, params.guide_blur_sigma);
        g = blurred;
      }
      if (l == 0) guide_filtered = g;
      const size_t n = static_cast<size_t>(lv.w) * lv.h;
      lv.eh.assign(n, 0.0f);
      lv.ev.assign(n, 0.0f);
      // lambda per pixel grows with the block size squared (see mrf.hpp).
      const float lambda = static_cast<float>(params.smoothness_weight * std::pow(static_cast<double>(lv.k), params.smoothness_scale_exponent));
      const float inv2s2 = static_cast<float>(1.0 / (2.0 * params.edge_sigma * params.edge_sigma));
      const float wmin = static_cast<float>(params.min_edge_weight);
      const int ch = g.channels();
      auto diff2 = [&](const float* a, const float* b) {
        float s = 0.0f;
        for (int c = 0; c < ch; ++c) s += (a[c] - b[c]) * (a[c] - b[c]);
        return s;
      };
      for (int y = 0; y < lv.h; ++y) {
        const float* row = g.ptr<float>(y);
        for (int x = 0; x < lv.w; ++x) {
          const size_t i = static_cast<size_t>(y) * lv.w + x;
          const float* c = row + x * ch;
          if (x > 0 && x + 1 < lv.w) {
            const float e = diff2(c, c - ch) + diff2(c, c + ch);
            lv.eh[i] = lambda * std::max(wmin, std::exp(-e * inv2s2));
          }
          if (y > 0 && y + 1 < lv.h) {
            const float e = diff2(c, g.ptr<float>(y - 1) + x * ch) + diff2(c, g.ptr<float>(y + 1) + x * ch);
            lv.ev[i] = lambda * std::max(wmin, std::exp(-e * inv2s2));
          }
        }
      }
      if (first_order) {
        lv.fh.assign(n, 0.0f);
        lv.fv.assign(n, 0.0f);
        const float lambda1 = static_cast<float>(params.first_order_weight *
                                                 std::pow(static_cast<double>(lv.k), params.first_order_scale_exponent));
        for (int y = 0; y < lv.h; ++y) {
          const float* row = g.ptr<float>(y);
          for (int x = 0; x < lv.w; ++x) {
            const size_t i = static_cast<size_t>(y) * lv.w + x;
            const float* c = row + x * ch;
            if (x + 1 < lv.w) lv.fh[i] = lambda1 * std::max(wmin, std::exp(-diff2(c, c + ch) * inv2s2));
            if (y + 1 < lv.h) {
              lv.fv[i] = lambda1 * std::max(wmin, std::exp(-diff2(c, g.ptr<float>(y + 1) + x * ch) * inv2s2));
            }
          }
        }
        lv.gh.resize(n);
        lv.gv.resize(n);
      }
      lv.ah.resize(n);
      lv.av.resize(n);
      lv.b.resize(n);
      lv.inv_diag.resize(n);
      lv.r.resize(n);
      lv.z.resize(n);
      lv.p.resize(n);
      lv.q.resize(n);
      lv.sh.resize(n);
      lv.sv.resize(n);
      lv.m.resize(static_cast<size_t>(wd) * hd);
      lv.ad.resize(static_cast<size_t>(wd) * hd);
    }
  }

  /// m_j = mean of x over block j.
  void block_means(const Level& lv, const float* x, float* m) const {
    const int k = lv.k;
    const float inv = 1.0f / static_cast<float>(k * k);
#pragma omp parallel for num_threads(nthreads) schedule(static)
    for (int j = 0; j < hd; ++j) {
      float* mr = m + static_cast<size_t>(j) * wd;
      for (int i = 0; i < wd; ++i) mr[i] = 0.0f;
      for (int dy = 0; dy < k; ++dy) {
        const float* xr = x + static_cast<size_t>(j * k + dy) * lv.w;
        for (int i = 0; i < wd; ++i) {
          float s = 0.0f;
          for (int dx = 0; dx < k; ++dx) s += xr[i * k + dx];
          mr[i] += s;
        }
      }
      for (int i = 0; i < wd; ++i) mr[i] *= inv;
    }
  }

  /// y = A p for the current quadratic of level lv; returns p . A p.
  double apply(Level& lv, const float* p, float* y) {
    const int w = lv.w, h = lv.h, k = lv.k;
    float* sh = lv.sh.data();
    float* sv = lv.sv.data();
    const float* ah = lv.ah.data();
    const float* av = lv.av.data();
#pragma omp parallel for num_threads(nthreads) schedule(static)
    for (int yy = 0; yy < h; ++yy) {
      const size_t o = static_cast<size_t>(yy) * w;
      const float* pr = p + o;
      float* shr = sh + o;
      float* svr = sv + o;
      shr[0] = 0.0f;
      shr[w - 1] = 0.0f;
      for (int x = 1; x + 1 < w; ++x) shr[x] = ah[o + x] * (pr[x - 1] - 2.0f * pr[x] + pr[x + 1]);
      if (yy > 0 && yy + 1 < h) {
        const float* pu = pr - w;
        const float* pd = pr + w;
        for (int x = 0; x < w; ++x) svr[x] = av[o + x] * (pu[x] - 2.0f * pr[x] + pd[x]);
      } else {
        for (int x = 0; x < w; ++x) svr[x] = 0.0f;
      }
    }
    block_means(lv, p, lv.m.data());
    const float inv_k2 = 1.0f / static_cast<float>(k * k);
    const float* m = lv.m.data();
    const float* ad = lv.ad.data();
    const float* gh = first_order ? lv.gh.data() : nullptr;  // null: no first-difference term
    const float* gv = first_order ? lv.gv.data() : nullptr;
    double pap = 0.0;
#pragma omp parallel for num_threads(nthreads) schedule(static) reduction(+ : pap)
    for (int yy = 0; yy < h; ++yy) {
      const size_t o = static_cast<size_t>(yy) * w;
      const float* shr = sh + o;
      const float* svr = sv + o;
      const float* svu = yy > 0 ? svr - w : nullptr;
      const float* svd = yy + 1 < h ? svr + w : nullptr;
      const size_t jo = static_cast<size_t>(yy / k) * wd;
      float* yr = y + o;
      const float* pr = p + o;
      double acc = 0.0;
      for (int x = 0; x < w; ++x) {
        float v = -2.0f * shr[x] - 2.0f * svr[x];
        if (x > 0) v += shr[x - 1];
        if (x + 1 < w) v += shr[x + 1];
        if (svu) v += svu[x];
        if (svd) v += svd[x];
        const size_t j = jo + static_cast<size_t>(x / k);
        v += ad[j] * m[j] * inv_k2;
        yr[x] = v;
        acc += static_cast<double>(v) * pr[x];
      }
      if (gh) {  // optional first-difference term, in its own pass so the default loop stays branch-free
        for (int x = 0; x < w; ++x) {
          const size_t i = o + x;
          float v = 0.0f;
          if (x + 1 < w) v += gh[i] * (pr[x] - pr[x + 1]);
          if (x > 0) v += gh[i - 1] * (pr[x] - pr[x - 1]);
          if (yy + 1 < h) v += gv[i] * (pr[x] - pr[x + w]);
          if (yy > 0) v += gv[i - w] * (pr[x] - pr[x - w]);
          yr[x] += v;
          acc += static_cast<double>(v) * pr[x];
        }
      }
      pap += acc;
    }
    return pap;
  }

  /// Full energy of x on level lv (the level's own lambda; levels[0] gives the problem's energy).
  double level_energy(const Level& lv, const float* x, std::vector<float>& m_scratch) const {
    const int w = lv.w, h = lv.h;
    m_scratch.resize(static_cast<size_t>(wd) * hd);
    block_means(lv, x, m_scratch.data());
    double e = 0.0;
    const double dd = delta_d, ds = delta_s;
    for (size_t j = 0; j < m_scratch.size(); ++j) {
      if (conf[j] > 0.0f) e += conf[j] * huber(m_scratch[j] - zdat[j], dd);
    }
    double es = 0.0;
#pragma omp parallel for num_threads(nthreads) schedule(static) reduction(+ : es)
    for (int yy = 0; yy < h; ++yy) {
      const size_t o = static_cast<size_t>(yy) * w;
      const float* xr = x + o;
      double acc = 0.0;
      for (int xx = 1; xx + 1 < w; ++xx) acc += lv.eh[o + xx] * huber(xr[xx - 1] - 2.0f * xr[xx] + xr[xx + 1], ds);
      if (yy > 0 && yy + 1 < h) {
        for (int xx = 0; xx < w; ++xx) acc += lv.ev[o + xx] * huber(xr[xx - w] - 2.0f * xr[xx] + xr[xx + w], ds);
      }
      if (first_order) {
        const double d1 = delta_1;
        for (int xx = 0; xx + 1 < w; ++xx) acc += lv.fh[o + xx] * huber(xr[xx + 1] - xr[xx], d1);
        if (yy + 1 < h) {
          for (int xx = 0; xx < w; ++xx) acc += lv.fv[o + xx] * huber(xr[xx + w] - xr[xx], d1);
        }
      }
      es += acc;
    }
    return e + es;
  }

  /// Builds the quadratic majoriser of the energy at lv.x: IRLS weights, rhs, preconditioner.
  void reweight(Level& lv) {
    const int w = lv.w, h = lv.h, k = lv.k;
    const float* x = lv.x.data();
    block_means(lv, x, lv.m.data());
    const float inv_k2 = 1.0f / static_cast<float>(k * k);
    for (size_t j = 0; j < lv.ad.size(); ++j) {
      lv.ad[j] = conf[j] > 0.0f ? conf[j] * huber_weight(lv.m[j] - zdat[j], delta_d) : 0.0f;
    }
    const float ds = delta_s;
#pragma omp parallel for num_threads(nthreads) schedule(static)
    for (int yy = 0; yy < h; ++yy) {
      const size_t o = static_cast<size_t>(yy) * w;
      const float* xr = x + o;
      lv.ah[o] = 0.0f;
      lv.ah[o + w - 1] = 0.0f;
      for (int xx = 1; xx + 1 < w; ++xx) {
        lv.ah[o + xx] = lv.eh[o + xx] * huber_weight(xr[xx - 1] - 2.0f * xr[xx] + xr[xx + 1], ds);
      }
      for (int xx = 0; xx < w; ++xx) {
        lv.av[o + xx] = (yy > 0 && yy + 1 < h)
                            ? lv.ev[o + xx] * huber_weight(xr[xx - w] - 2.0f * xr[xx] + xr[xx + w], ds)
                            : 0.0f;
      }
      if (first_order) {
        const float d1 = delta_1;
        for (int xx = 0; xx < w; ++xx) {
          lv.gh[o + xx] = xx + 1 < w ? lv.fh[o + xx] * huber_weight(xr[xx + 1] - xr[xx], d1) : 0.0f;
          lv.gv[o + xx] = yy + 1 < h ? lv.fv[o + xx] * huber_weight(xr[xx + w] - xr[xx], d1) : 0.0f;
        }
      }
    }
#pragma omp parallel for num_threads(nthreads) schedule(static)
    for (int yy = 0; yy < h; ++yy) {
      const size_t o = static_cast<size_t>(yy) * w;
      const size_t jo = static_cast<size_t>(yy / k) * wd;
      for (int xx = 0; xx < w; ++xx) {
        const size_t i = o + xx;
        float d = 4.0f * lv.ah[i] + 4.0f * lv.av[i];
        if (xx > 0) d += lv.ah[i - 1];
        if (xx + 1 < w) d += lv.ah[i + 1];
        if (yy > 0) d += lv.av[i - w];
        if (yy + 1 < h) d += lv.av[i + w];
        if (first_order) {
          d += lv.gh[i] + lv.gv[i];
          if (xx > 0) d += lv.gh[i - 1];
          if (yy > 0) d += lv.gv[i - w];
        }
        const size_t j = jo + static_cast<size_t>(xx / k);
        d += lv.ad[j] * inv_k2 * inv_k2;
        lv.inv_diag[i] = d > 0.0f ? 1.0f / d : 0.0f;
        lv.b[i] = lv.ad[j] * zdat[j] * inv_k2;
      }
    }
  }

  /// Runs up to n preconditioned CG iterations on the current quadratic from lv.x (stops early on
  /// budget exhaustion when `budgeted`). Returns the number of iterations done.
  int conjugate_gradient(Level& lv, int n, bool budgeted) {
    const size_t sz = lv.x.size();
    float* x = lv.x.data();
    float* r = lv.r.data();
    float* z = lv.z.data();
    float* p = lv.p.data();
    float* q = lv.q.data();
    const float* md = lv.inv_diag.data();
    const float* b = lv.b.data();
    const long isz = static_cast<long>(sz);
    apply(lv, x, q);
    double rz = 0.0;
#pragma omp parallel for num_threads(nthreads) schedule(static) reduction(+ : rz)
    for (long i = 0; i < isz; ++i) {
      r[i] = b[i] - q[i];
      z[i] = md[i] * r[i];
      p[i] = z[i];
      rz += static_cast<double>(r[i]) * z[i];
    }
    int it = 0;
    for (; it < n; ++it) {
      if (budgeted && out_of_budget()) break;
      if (!(rz > 1e-30)) break;
      const double pap = apply(lv, p, q);
      if (!(pap > 0.0)) break;
      const float alpha = static_cast<float>(rz / pap);
      double rz_new = 0.0;
#pragma omp parallel for num_threads(nthreads) schedule(static) reduction(+ : rz_new)
      for (long i = 0; i < isz; ++i) {
        x[i] += alpha * p[i];
        r[i] -= alpha * q[i];
        z[i] = md[i] * r[i];
        rz_new += static_cast<double>(r[i]) * z[i];
      }
      const float beta = static_cast<float>(rz_new / rz);
      rz = rz_new;
#pragma omp parallel for num_threads(nthreads) schedule(static)
      for (long i = 0; i < isz; ++i) p[i] = z[i] + beta * p[i];
      if (budgeted) --call_cg_left;
    }
    return it;
  }

  /// Initialises fine.x from coarse.x by joint bilateral upsampling (Kopf et al. 2007): each fine
  /// pixel averages the 3x3 nearest coarse pixels with a spatial Gaussian times a colour-similarity
  /// weight, so interpolation does not blur depth across colour edges.
  void joint_bilateral_upsample(const Level& coarse, Level& fine) const {
    const double rx = static_cast<double>(coarse.w) / fine.w, ry = static_cast<double>(coarse.h) / fine.h;
    const int ch = fine.guide.channels();
    const float inv2s2 = static_cast<float>(1.0 / (2.0 * params.edge_sigma * params.edge_sigma));
    fine.x.assign(static_cast<size_t>(fine.w) * fine.h, 0.0f);
#pragma omp parallel for num_threads(nthreads) schedule(static)
    for (int y = 0; y < fine.h; ++y) {
      const float* gf = fine.guide.ptr<float>(y);
      const double cyf = (y + 0.5) * ry - 0.5;
      const int cy0 = static_cast<int>(std::lround(cyf));
      for (int x = 0; x < fine.w; ++x) {
        const double cxf = (x + 0.5) * rx - 0.5;
        const int cx0 = static_cast<int>(std::lround(cxf));
        double sw = 0.0, sv = 0.0;
        for (int dy = -1; dy <= 1; ++dy) {
          const int yy = std::clamp(cy0 + dy, 0, coarse.h - 1);
          const float* gc = coarse.guide.ptr<float>(yy);
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = std::clamp(cx0 + dx, 0, coarse.w - 1);
            const double ddx = xx - cxf, ddy = yy - cyf;
            float c2 = 0.0f;
            for (int c = 0; c < ch; ++c) {
              const float e = gf[x * ch + c] - gc[xx * ch + c];
              c2 += e * e;
            }
            const double wgt = std::exp(-(ddx * ddx + ddy * ddy) * 0.5 - static_cast<double>(c2 * inv2s2)) + 1e-12;
            sw += wgt;
            sv += wgt * coarse.x[static_cast<size_t>(yy) * coarse.w + xx];
          }
        }
        fine.x[static_cast<size_t>(y) * fine.w + x] = static_cast<float>(sv / sw);
      }
    }
  }

  void initialise() {
    Level& coarse = levels.back();
    // Coarsest level has block size 1: the measurement raster, filled where missing.
    cv::Mat filled = fill_missing(depth_in, 0.0f);
    coarse.x.assign(filled.begin<float>(), filled.end<float>());
    for (size_t l = levels.size() - 1; l >= 1; --l) {
      Level& lv = levels[l];
      for (int o = 0; o < params.coarse_outer_iterations; ++o) {
        if (out_of_budget()) break;
        reweight(lv);
        conjugate_gradient(lv, params.cg_iterations_per_reweight, false);
      }
      joint_bilateral_upsample(lv, levels[l - 1]);
    }
    std::vector<float> scratch;
    energy_now = level_energy(levels[0], levels[0].x.data(), scratch);
    initialised = true;
    converged = false;
    traces.clear();
    traces.push_back(MrfTrace{elapsed_total(), cg_total, energy_now});
  }

  /// One IRLS outer iteration of the second-order model at full scale (reweighting, then up to n CG
  /// iterations); sets `converged` when the energy stops decreasing.
  void irls_step(int n, std::vector<float>& scratch) {
    Level& lv = levels[0];
    lv.x_prev = lv.x;
    reweight(lv);
    const int done = conjugate_gradient(lv, n, true);
    if (done == 0 && !out_of_budget()) {  // residual vanished: the quadratic is solved exactly
      converged = true;
      return;
    }
    cg_total += done;
    ++outer_total;
    const double e = level_energy(lv, lv.x.data(), scratch);
    if (e > energy_now) {
      // Only floating-point rounding can raise the energy of an MM step: keep the better iterate.
      lv.x.swap(lv.x_prev);
      converged = true;
    } else {
      const double decrease = energy_now - e;
      energy_now = e;
      // A step cut short by the budget is not evidence of convergence.
      if (done == n && decrease <= params.convergence_tolerance * std::max(std::abs(e), 1e-300)) {
        converged = true;
      }
    }
    traces.push_back(MrfTrace{elapsed_total(), cg_total, energy_now});
  }

  MrfStatus run(const MrfBudget& budget, bool restart) {
    call_start = Clock::now();
    call_seconds_limit = budget.max_seconds;
    call_cg_left = budget.max_cg_iterations;
    seconds_before_call = seconds_total;
    if (restart || !initialised) {
      cg_total = 0;
      outer_total = 0;
      if (restart) seconds_before_call = seconds_total = 0.0;
      initialise();
      tgv.v1.clear();
    }
    std::vector<float> scratch;
    if (use_tgv) {
      Level& lv = levels[0];
      const long warm = params.tgv_warm_start_iterations;
      while (!out_of_budget()) {
        if (tgv.v1.empty()) {
          // Warm start: IRLS iterations of the second-order model, then the primal-dual solver.
          if (cg_total < warm && !converged) {
            irls_step(static_cast<int>(std::min<long>(params.cg_iterations_per_reweight, warm - cg_total)), scratch);
            continue;
          }
          converged = false;
          if (cg_total == 0) traces.clear();  // no IRLS step: the trace starts with the TGV energy
          tgv_start();
          energy_now = tgv_energy(lv.x.data());
          traces.push_back(MrfTrace{elapsed_total(), cg_total, energy_now});
        }
        if (converged) break;
        int done = 0;
        for (; done < params.tgv_iterations_per_check && !out_of_budget(); ++done) {
          tgv_iterate();
          --call_cg_left;
        }
        cg_total += done;
        ++outer_total;
        const double e = tgv_energy(lv.x.data());
        // The primal-dual energy is not monotone per step: converged when an outer step changes it by
        // less than the tolerance, either way.
        if (done == params.tgv_iterations_per_check &&
            std::abs(energy_now - e) <= params.convergence_tolerance * std::max(std::abs(e), 1e-300)) {
          converged = true;
        }
        energy_now = e;
        traces.push_back(MrfTrace{elapsed_total(), cg_total, energy_now});
      }
      seconds_total = elapsed_total();
      return status();
    }
    // The pipeline's default path: IRLS of the second-order model until convergence or the budget.
    while (!converged && !out_of_budget()) irls_step(params.cg_iterations_per_reweight, scratch);
    seconds_total = elapsed_total();
    return status();
  }

  MrfStatus status() const {
    return MrfStatus{converged, cg_total, outer_total, seconds_total, energy_now};
  }
};

MrfSolver::MrfSolver(const cv::Mat& depth, const cv::Mat& guide, int scale, const MrfParams& params,
                     const cv::Mat& confidence)
    : impl_(std::make_unique<Impl>()) {
  params.validate();
  if (scale < 1) throw std::invalid_argument("MrfSolver: scale must be >= 1, got " + std::to_string(scale));
  if (depth.empty() || depth.type() != CV_32FC1) {
    throw std::invalid_argument("MrfSolver: depth must be a non-empty CV_32FC1 image");
  }
  if (depth.cols < 3 || depth.rows < 3) throw std::invalid_argument("MrfSolver: depth must be at least 3x3");
  if (guide.empty() || (guide.type() != CV_8UC3 && guide.type() != CV_8UC1)) {
    throw std::invalid_argument("MrfSolver: guide must be a non-empty CV_8UC3 or CV_8UC1 image");
  }
  if (guide.cols != depth.cols * scale || guide.rows != depth.rows * scale) {
    throw std::invalid_argument("MrfSolver: guide is " + std::to_string(guide.cols) + "x" +
                                std::to_string(guide.rows) + " but depth " + std::to_string(depth.cols) + "x" +
                                std::to_string(depth.rows) + " times scale " + std::to_string(scale) + " is " +
                                std::to_string(depth.cols * scale) + "x" + std::to_string(depth.rows * scale));
  }
  if (!confidence.empty() && (confidence.type() != CV_32FC1 || confidence.size() != depth.size())) {
    throw std::invalid_argument("MrfSolver: confidence must be CV_32FC1 of the depth image's size");
  }
  Impl& s = *impl_;
  s.params = params;
  s.scale = scale;
  s.wd = depth.cols;
  s.hd = depth.rows;
  s.nthreads = params.threads > 0 ? params.threads : omp_get_max_threads();
  s.depth_in = depth.clone();
  const size_t nd = static_cast<size_t>(s.wd) * s.hd;
  s.zdat.assign(nd, 0.0f);
  s.conf.assign(nd, 0.0f);
  size_t nvalid = 0;
  for (int y = 0; y < s.hd; ++y) {
    for (int x = 0; x < s.wd; ++x) {
      const size_t j = static_cast<size_t>(y) * s.wd + x;
      float v = depth.at<float>(y, x);
      float c = confidence.empty() ? 1.0f : confidence.at<float>(y, x);
      if (!std::isfinite(c) || c < 0.0f) {
        throw std::invalid_argument("MrfSolver: confidence must be finite and >= 0 (pixel " + std::to_string(x) +
                                    "," + std::to_string(y) + ")");
      }
      if (!std::isfinite(v)) {
        s.depth_in.at<float>(y, x) = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      s.zdat[j] = v;
      s.conf[j] = c;
      if (c > 0.0f) ++nvalid;
    }
  }
  if (nvalid == 0) throw std::invalid_argument("MrfSolver: depth has no valid measurement");
  s.sigma = params.noise_sigma > 0.0 ? params.noise_sigma : estimate_noise_sigma(s.depth_in);
  if (!(s.sigma > 0.0)) {
    // Noise-free (or too few) measurements: use a small fraction of the depth range instead.
    double lo = 0.0, hi = 0.0;
    cv::minMaxIdx(s.depth_in, &lo, &hi, nullptr, nullptr, s.depth_in == s.depth_in);
    s.sigma = std::max(1e-3 * std::max(std::abs(lo), std::abs(hi)), 1e-6);
  }
  s.delta_d = static_cast<float>(params.data_huber * s.sigma);
  s.delta_s = static_cast<float>(params.smooth_huber * s.sigma);
  s.delta_1 = static_cast<float>(params.first_order_huber * s.sigma);
  s.first_order = params.first_order_weight > 0.0;
  s.build_levels(guide);
  s.use_tgv = params.model == MrfParams::Model::kAnisotropicTgv;
  if (s.use_tgv) s.tgv_build();
}

MrfSolver::~MrfSolver() = default;
MrfSolver::MrfSolver(MrfSolver&&) noexcept = default;
MrfSolver& MrfSolver::operator=(MrfSolver&&) noexcept = default;

MrfStatus MrfSolver::solve(const MrfBudget& budget) { return impl_->run(budget, true); }
MrfStatus MrfSolver::resume(const MrfBudget& budget) { return impl_->run(budget, false); }

cv::Mat MrfSolver::depth() const {
  if (!impl_->initialised) return cv::Mat();
  const Level& lv = impl_->levels[0];
  return cv::Mat(lv.h, lv.w, CV_32FC1, const_cast<float*>(lv.x.data())).clone();
}

double MrfSolver::energy(const cv::Mat& depth) const {
  const Level& lv = impl_->levels[0];
  if (depth.type() != CV_32FC1 || depth.cols != lv.w || depth.rows != lv.h) {
    throw std::invalid_argument("MrfSolver::energy: depth must be CV_32FC1 of the guide's size");
  }
  cv::Mat c = depth.isContinuous() ? depth : depth.clone();
  if (impl_->use_tgv) {
    if (impl_->tgv.v1.empty()) throw std::logic_error("MrfSolver::energy: the TGV model needs solve() first");
    return impl_->tgv_energy(c.ptr<float>());
  }
  std::vector<float> scratch;
  return impl_->level_energy(lv, c.ptr<float>(), scratch);
}

MrfStatus MrfSolver::status() const { return impl_->status(); }
const std::vector<MrfTrace>& MrfSolver::trace() const { return impl_->traces; }
double MrfSolver::noise_sigma() const { return impl_->sigma; }

cv::Mat upsample_depth_mrf(const cv::Mat& depth, const cv::Mat& guide, int scale, const MrfParams& params,
                           const MrfBudget& budget, const cv::Mat& confidence) {
  MrfSolver solver(depth, guide, scale, params, confidence);
  solver.solve(budget);
  return solver.depth();
}

}  // namespace mantis_fusion
