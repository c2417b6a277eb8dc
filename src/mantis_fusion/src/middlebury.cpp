#include "mantis_fusion/middlebury.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

namespace mantis_fusion {

namespace {

cv::Mat read_image(const std::string& path, int flags, int expected_type) {
  if (!std::filesystem::exists(path)) throw std::runtime_error("Middlebury: missing file " + path);
  cv::Mat m = cv::imread(path, flags);
  if (m.empty()) throw std::runtime_error("Middlebury: cannot decode image " + path);
  if (m.type() != expected_type) {
    throw std::runtime_error("Middlebury: " + path + " has OpenCV type " + std::to_string(m.type()) +
                             ", expected " + std::to_string(expected_type));
  }
  return m;
}

}  // namespace

MrfParams middlebury_mrf_params() {
  MrfParams p;
  p.min_edge_weight = 0.002;
  p.first_order_weight = 20.0;
  p.first_order_huber = 0.0125;
  p.first_order_scale_exponent = 0.0;
  p.model = MrfParams::Model::kAnisotropicTgv;  // its tgv_* defaults are the values tuned here
  p.tgv_warm_start_iterations = 1000;
  return p;
}

long middlebury_mrf_iterations() { return 1100; }

namespace {

/// One factor's changes to middlebury_mrf_params() (chosen per factor, see middlebury.hpp).
struct FactorSet {
  int factor;
  double smoothness_weight;   // IRLS model (coarse-to-fine start, warm start)
  double first_order_weight;  // IRLS model
  double tgv_alpha1, tgv_alpha0, tgv_huber, tgv_tensor_beta;
  long warm_start;  // tgv_warm_start_iterations
  long iterations;  // full-scale budget: warm start + primal-dual iterations
};

const FactorSet* factor_set(int factor) {
  static const FactorSet kSets[] = {
      {2, 0.625, 160.0, 0.633, 160.0, 0.00625, 62.5, 1, 1601},
      {4, 0.625, 160.0, 0.633, 160.0, 0.0125, 125.0, 1, 401},
      {8, 5.0, 40.0, 0.267, 160.0, 0.0125, 125.0, 1, 801},
      {16, 2.5, 40.0, 0.150, 160.0, 0.0125, 125.0, 0, 3200},
  };
  for (const FactorSet& s : kSets) {
    if (s.factor == factor) return &s;
  }
  return nullptr;
}

}  // namespace

MrfParams middlebury_mrf_params(int factor) {
  if (factor < 1) throw std::invalid_argument("middlebury_mrf_params: factor must be >= 1, got " + std::to_string(factor));
  MrfParams p = middlebury_mrf_params();
  const FactorSet* s = factor_set(factor);
  if (s == nullptr) return p;  // no per-factor set: the factor-independent one
  p.noise_sigma = 5.0;  // the benchmark's noise level, not estimated (see middlebury.hpp)
  p.smoothness_weight = s->smoothness_weight;
  p.first_order_weight = s->first_order_weight;
  p.tgv_alpha1 = s->tgv_alpha1;
  p.tgv_alpha0 = s->tgv_alpha0;
  p.tgv_huber = s->tgv_huber;
  p.tgv_tensor_beta = s->tgv_tensor_beta;
  p.tgv_warm_start_iterations = s->warm_start;
  return p;
}

long middlebury_mrf_iterations(int factor) {
  if (factor < 1) {
    throw std::invalid_argument("middlebury_mrf_iterations: factor must be >= 1, got " + std::to_string(factor));
  }
  const FactorSet* s = factor_set(factor);
  return s == nullptr ? middlebury_mrf_iterations() : s->iterations;
}

double rmse(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.channels() != 1 || b.channels() != 1) {
    throw std::invalid_argument("rmse: images must be single-channel and of equal size");
  }
  cv::Mat fa, fb;
  a.convertTo(fa, CV_64F);
  b.convertTo(fb, CV_64F);
  cv::Mat d = fa - fb;
  return std::sqrt(cv::mean(d.mul(d))[0]);
}

MiddleburyReport evaluate_middlebury(const std::string& dir, const MiddleburyOptions& options,
                                     const std::function<void(const MiddleburyCase&)>& progress) {
  if (options.scenes.empty() || options.factors.empty()) {
    throw std::invalid_argument("evaluate_middlebury: scenes and factors must not be empty");
  }
  if (options.run_mrf && (!options.mrf_params || !options.mrf_budget)) {
    throw std::invalid_argument("evaluate_middlebury: mrf_params and mrf_budget must be set when run_mrf is true");
  }
  MiddleburyReport report;
  std::map<std::string, double> log_sum;
  for (const std::string& scene : options.scenes) {
    const std::string sdir = dir + "/" + scene + "/";
    cv::Mat gt = read_image(sdir + "gt.png", cv::IMREAD_GRAYSCALE, CV_8UC1);
    cv::Mat color = read_image(sdir + "color.png", cv::IMREAD_COLOR, CV_8UC3);
    if (color.size() != gt.size()) throw std::runtime_error("Middlebury: " + sdir + "color.png size differs from gt.png");
    for (int k : options.factors) {
      if (k < 1) throw std::invalid_argument("evaluate_middlebury: factor must be >= 1");
      const std::string dpath = sdir + "depth_x" + std::to_string(k) + "_noisy.png";
      cv::Mat low = read_image(dpath, cv::IMREAD_GRAYSCALE, CV_8UC1);
      if (low.cols * k != gt.cols || low.rows * k != gt.rows) {
        throw std::runtime_error("Middlebury: " + dpath + " is " + std::to_string(low.cols) + "x" +
                                 std::to_string(low.rows) + ", expected gt size / " + std::to_string(k));
      }
      cv::Mat g = gt, c = color, lo = low;
      if (options.crop > 0) {
        // Centred crop aligned to the measurement blocks.
        const int cw = std::min(options.crop, gt.cols) / k * k, chh = std::min(options.crop, gt.rows) / k * k;
        const int x0 = (gt.cols - cw) / 2 / k * k, y0 = (gt.rows - chh) / 2 / k * k;
        g = gt(cv::Rect(x0, y0, cw, chh)).clone();
        c = color(cv::Rect(x0, y0, cw, chh)).clone();
        lo = low(cv::Rect(x0 / k, y0 / k, cw / k, chh / k)).clone();
      }
      MiddleburyCase mc;
      mc.scene = scene;
      mc.factor = k;
      cv::Mat bilinear, bicubic, jbf, guided;
      cv::resize(lo, bilinear, g.size(), 0, 0, cv::INTER_LINEAR);
      cv::resize(lo, bicubic, g.size(), 0, 0, cv::INTER_CUBIC);
      cv::ximgproc::jointBilateralFilter(c, bicubic, jbf, 9, 25.0, 9.0);
      cv::ximgproc::guidedFilter(c, bicubic, guided, 8, (0.1 * 255.0) * (0.1 * 255.0));
      mc.rmse["bilinear"] = rmse(bilinear, g);
      mc.rmse["bicubic"] = rmse(bicubic, g);
      mc.rmse["joint_bilateral"] = rmse(jbf, g);
      mc.rmse["guided"] = rmse(guided, g);
      if (options.run_mrf) {
        cv::Mat lof;
        lo.convertTo(lof, CV_32F);
        const MrfParams params = options.mrf_params(k);
        MrfSolver solver(lof, c, k, params);
        const MrfStatus st = solver.solve(options.mrf_budget(k));
        // The MRF result is compared as float (not re-quantised to 8 bits), clamped to [0, 255].
        cv::Mat d = solver.depth();
        cv::min(cv::max(d, 0.0), 255.0, d);
        mc.rmse["mrf"] = rmse(d, g);
        mc.mrf_seconds = st.seconds;
        mc.mrf_cg_iterations = st.cg_iterations;
      }
      for (const auto& [name, v] : mc.rmse) log_sum[name] += std::log(std::max(v, 1e-12));
      report.cases.push_back(mc);
      if (progress) progress(report.cases.back());
    }
  }
  for (const auto& [name, s] : log_sum) {
    report.geomean_rmse[name] = std::exp(s / static_cast<double>(report.cases.size()));
  }
  return report;
}

}  // namespace mantis_fusion
