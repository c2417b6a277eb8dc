// mantis-fusion: offline depth-fusion verbs.
//   mantis-fusion upsample --image I --depth D --out O [--scale K]
//   mantis-fusion eval-middlebury DIR [--json]

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "mantis_fusion/middlebury.hpp"
#include "mantis_fusion/mrf.hpp"

namespace {

using mantis_fusion::MrfBudget;
using mantis_fusion::MrfParams;

/// Registers the MrfParams options on `app` (bound to p) and returns them.
std::vector<CLI::Option*> add_mrf_param_options(CLI::App& app, MrfParams& p) {
  std::vector<CLI::Option*> opts;
  // An option bound to one field, its default shown in --help.
  const auto add = [&](const char* name, auto& field, const char* help) {
    opts.push_back(app.add_option(name, field, help)->capture_default_str());
  };
  add("--lambda", p.smoothness_weight, "smoothness weight (MrfParams.smoothness_weight)");
  add("--lambda-exponent", p.smoothness_scale_exponent, "exponent of the scale in the per-pixel smoothness weight");
  add("--noise-sigma", p.noise_sigma, "measurement noise sigma in depth units (0 = estimate)");
  add("--data-huber", p.data_huber, "data Huber threshold, in noise sigmas");
  add("--smooth-huber", p.smooth_huber, "second-difference Huber threshold, in noise sigmas");
  add("--edge-sigma", p.edge_sigma, "colour difference (8-bit) scale of the edge weights");
  add("--guide-blur", p.guide_blur_sigma, "Gaussian blur (pixels) of the guide before edge weights");
  add("--min-edge-weight", p.min_edge_weight, "lower bound of edge weights");
  add("--first-order", p.first_order_weight,
      "weight of the optional edge-weighted Huber first-difference term (0 = second order only)");
  add("--first-order-exponent", p.first_order_scale_exponent,
      "exponent of the scale in the per-pixel first-difference weight");
  add("--first-order-huber", p.first_order_huber, "first-difference Huber threshold, in noise sigmas");
  static const std::map<std::string, MrfParams::Model> kModels{{"irls", MrfParams::Model::kSecondOrderIrls},
                                                                  {"tgv", MrfParams::Model::kAnisotropicTgv}};
  opts.push_back(app.add_option("--model", p.model,
                 "energy model: irls (second differences, IRLS + PCG) or tgv (anisotropic TGV, primal-dual)")
      ->transform(CLI::CheckedTransformer(kModels, CLI::ignore_case)));
  add("--tgv-alpha1", p.tgv_alpha1, "TGV: weight of |S (grad u - w)|");
  add("--tgv-alpha0", p.tgv_alpha0, "TGV: weight of |grad w| (slope field)");
  add("--tgv-huber", p.tgv_huber, "TGV: Huber width of both norms, in noise sigmas");
  add("--tgv-data-weight", p.tgv_data_weight, "TGV: data weight per measurement");
  add("--tgv-data-exponent", p.tgv_data_scale_exponent,
      "TGV: exponent of the scale in the data weight");
  add("--tgv-beta", p.tgv_tensor_beta, "TGV: tensor across-edge weight exp(-beta |grad I|^gamma)");
  add("--tgv-gamma", p.tgv_tensor_gamma, "TGV: tensor exponent gamma");
  add("--tgv-min", p.tgv_tensor_min, "TGV: lower bound of the across-edge weight");
  add("--tgv-warm-start", p.tgv_warm_start_iterations,
      "TGV: IRLS CG iterations of the second-order model before the primal-dual solver");
  add("--tgv-check-every", p.tgv_iterations_per_check, "TGV: primal-dual iterations per energy check");
  add("--tgv-step-ratio", p.tgv_step_ratio, "TGV: primal/dual step-size ratio (convergence speed; the minimiser does not depend on it)");
  add("--cg-per-reweight", p.cg_iterations_per_reweight, "CG iterations per IRLS reweighting");
  add("--coarse-iterations", p.coarse_outer_iterations, "IRLS iterations on each coarse level");
  add("--tolerance", p.convergence_tolerance, "relative energy decrease that counts as converged");
  add("--threads", p.threads, "solver threads (0 = OpenMP default)");
  return opts;
}

void add_mrf_options(CLI::App& app, MrfParams& p, double& max_seconds, long& max_iterations) {
  add_mrf_param_options(app, p);
  app.add_option("--max-seconds", max_seconds, "time budget of the solver in seconds (default: unbounded)");
  app.add_option("--max-iterations", max_iterations,
                 "full-scale CG iteration budget of the solver (machine-independent; 0 = unbounded)")
      ->capture_default_str();
}

MrfBudget make_budget(double max_seconds, long max_iterations) {
  MrfBudget b;
  b.max_seconds = max_seconds;
  if (max_iterations > 0) b.max_cg_iterations = max_iterations;
  return b;
}

int run_upsample(const std::string& image_path, const std::string& depth_path, const std::string& out_path,
                 int scale, double missing_value, bool has_missing, const MrfParams& params, const MrfBudget& budget) {
  cv::Mat guide = cv::imread(image_path, cv::IMREAD_UNCHANGED);
  if (guide.empty()) throw std::runtime_error("cannot read guide image " + image_path);
  if (guide.depth() != CV_8U || (guide.channels() != 1 && guide.channels() != 3 && guide.channels() != 4)) {
    throw std::runtime_error("guide image " + image_path + " must be 8-bit grey, BGR or BGRA");
  }
  if (guide.channels() == 4) cv::cvtColor(guide, guide, cv::COLOR_BGRA2BGR);
  cv::Mat raw = cv::imread(depth_path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (raw.empty()) throw std::runtime_error("cannot read depth image " + depth_path);
  const int in_depth = raw.depth();
  if (in_depth != CV_8U && in_depth != CV_16U && in_depth != CV_32F) {
    throw std::runtime_error("depth image " + depth_path + " must be 8-bit, 16-bit or 32-bit float");
  }
  cv::Mat depth;
  raw.convertTo(depth, CV_32F);
  if (has_missing) {
    depth.setTo(std::numeric_limits<float>::quiet_NaN(), depth == static_cast<float>(missing_value));
  }
  if (scale == 0) {
    if (guide.cols % depth.cols != 0 || guide.cols / depth.cols * depth.rows != guide.rows) {
      throw std::runtime_error("cannot infer --scale: guide " + std::to_string(guide.cols) + "x" +
                               std::to_string(guide.rows) + " is not an integer multiple of depth " +
                               std::to_string(depth.cols) + "x" + std::to_string(depth.rows));
    }
    scale = guide.cols / depth.cols;
  }
  spdlog::info("upsampling {}x{} depth by {} with guide {}", depth.cols, depth.rows, scale, image_path);
  mantis_fusion::MrfSolver solver(depth, guide, scale, params);
  const auto st = solver.solve(budget);
  spdlog::info("MRF: {} CG iterations, {} reweightings, {:.3f} s, energy {:.6g}, converged {}", st.cg_iterations,
               st.outer_iterations, st.seconds, st.energy, st.converged);
  cv::Mat out = solver.depth();
  const std::string ext = std::filesystem::path(out_path).extension().string();
  if (ext == ".png" && in_depth != CV_32F) {
    cv::Mat q;
    out.convertTo(q, in_depth);  // rounds and saturates
    if (!cv::imwrite(out_path, q)) throw std::runtime_error("cannot write " + out_path);
  } else {
    if (ext == ".png") throw std::runtime_error("float depth cannot be written as PNG; use .tiff or .exr: " + out_path);
    if (!cv::imwrite(out_path, out)) throw std::runtime_error("cannot write " + out_path);
  }
  spdlog::info("wrote {}", out_path);
  return 0;
}

void print_table(const mantis_fusion::MiddleburyReport& r) {
  const auto& methods = mantis_fusion::middlebury_methods();
  std::printf("%-14s", "case");
  for (const auto& m : methods) std::printf(" %16s", m.c_str());
  std::printf(" %9s\n", "mrf_s");
  for (const auto& c : r.cases) {
    std::printf("%-14s", mantis_fusion::MiddleburyReport::key(c).c_str());
    for (const auto& m : methods) {
      auto it = c.rmse.find(m);
      if (it == c.rmse.end()) {
        std::printf(" %16s", "-");
      } else {
        std::printf(" %16.3f", it->second);
      }
    }
    std::printf(" %9.2f\n", c.mrf_seconds);
  }
  std::printf("%-14s", "geomean");
  for (const auto& m : methods) {
    auto it = r.geomean_rmse.find(m);
    if (it == r.geomean_rmse.end()) {
      std::printf(" %16s", "-");
    } else {
      std::printf(" %16.3f", it->second);
    }
  }
  std::printf("\n");
}

void print_json(const mantis_fusion::MiddleburyReport& r) {
  std::string s = "{";
  bool first_method = true;
  for (const auto& m : mantis_fusion::middlebury_methods()) {
    auto g = r.geomean_rmse.find(m);
    if (g == r.geomean_rmse.end()) continue;
    if (!first_method) s += ", ";
    first_method = false;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4f", g->second);
    s.append("\"").append(m).append("\": {\"geomean_rmse\": ").append(buf).append(", \"rmse\": {");
    bool first = true;
    for (const auto& c : r.cases) {
      std::snprintf(buf, sizeof buf, "%.4f", c.rmse.at(m));
      if (!first) s += ", ";
      first = false;
      s.append("\"").append(mantis_fusion::MiddleburyReport::key(c)).append("\": ").append(buf);
    }
    s += "}}";
  }
  s += "}";
  std::cout << s << std::endl;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mantis-fusion: depth fusion tools (super-resolution MRF, Middlebury evaluation)"};
  app.require_subcommand(1);

  MrfParams up_params;
  double up_seconds = std::numeric_limits<double>::infinity();
  long up_iterations = 0;
  std::string image, depth, out;
  int scale = 0;
  double missing = 0.0;
  auto* up = app.add_subcommand("upsample",
                                "upsample a low-resolution depth image guided by a colour image (MRF). Depth: "
                                "8/16-bit PNG or 32-bit float TIFF/EXR; output keeps the integer type for .png, "
                                "float for .tiff/.exr");
  up->add_option("--image", image, "guide colour image (8-bit)")->required()->check(CLI::ExistingFile);
  up->add_option("--depth", depth, "low-resolution depth image")->required()->check(CLI::ExistingFile);
  up->add_option("--out", out, "output depth image at the guide's resolution")->required();
  up->add_option("--scale", scale, "integer upsampling factor (default: guide size / depth size)");
  auto* miss = up->add_option("--missing-value", missing, "depth value meaning 'no measurement' (e.g. 0)");
  add_mrf_options(*up, up_params, up_seconds, up_iterations);

  // Defaults of the evaluation: the parameter set tuned on this benchmark (see middlebury.hpp);
  // every --option overrides its field.
  // Each factor's tuned set is middlebury_mrf_params(factor); the options given on the command line
  // are re-applied on top of it (ev_params only collects them; its defaults shown by --help are the
  // factor-independent base set).
  MrfParams ev_params = mantis_fusion::middlebury_mrf_params();
  double ev_seconds = std::numeric_limits<double>::infinity();
  long ev_iterations = 0;  // default: each factor's tuned budget (reproducible on any machine)
  std::string dir;
  bool json = false;
  bool baselines_only = false;
  int crop = 0;
  std::vector<std::string> scenes{"dolls", "laundry", "reindeer"};
  std::vector<int> factors{2, 4, 8, 16};
  auto* ev = app.add_subcommand("eval-middlebury",
                                "RMSE (8-bit units, all pixels) of the MRF and of bilinear, bicubic, joint "
                                "bilateral and guided-filter baselines on the noisy-Middlebury layout; geometric "
                                "mean over scenes x factors");
  ev->add_option("DIR", dir, "folder with dolls/ laundry/ reindeer/")->required()->check(CLI::ExistingDirectory);
  ev->add_flag("--json", json, "print exactly one JSON object keyed by method");
  ev->add_flag("--baselines-only", baselines_only, "skip the MRF");
  ev->add_option("--crop", crop, "evaluate a centred crop of this many pixels (0 = full images)");
  ev->add_option("--scenes", scenes, "scenes to evaluate")->capture_default_str();
  ev->add_option("--factors", factors, "upsampling factors to evaluate")->capture_default_str();
  const std::vector<CLI::Option*> ev_mrf_options = add_mrf_param_options(*ev, ev_params);
  ev->add_option("--max-seconds", ev_seconds, "time budget of the solver in seconds per case (default: unbounded)");
  ev->add_option("--max-iterations", ev_iterations,
                 "full-scale CG iteration budget per case (default: the tuned budget of each factor, "
                 "middlebury_mrf_iterations(factor); 0 = unbounded)");

  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("mantis-fusion"));
  try {
    if (*up) {
      return run_upsample(image, depth, out, scale, missing, miss->count() > 0, up_params,
                          make_budget(up_seconds, up_iterations));
    }
    mantis_fusion::MiddleburyOptions opt;
    // The MRF options given, as arguments to re-parse onto each factor's set (CLI11 parses a
    // reversed vector).
    std::vector<std::string> given;
    for (const CLI::Option* o : ev_mrf_options) {
      for (const std::string& r : o->results()) {
        given.push_back(o->get_name());
        given.push_back(r);
      }
    }
    std::reverse(given.begin(), given.end());
    opt.mrf_params = [given](int factor) {
      MrfParams p = mantis_fusion::middlebury_mrf_params(factor);
      CLI::App overrides;
      add_mrf_param_options(overrides, p);
      std::vector<std::string> args = given;
      overrides.parse(args);
      return p;
    };
    const bool iterations_given = ev->count("--max-iterations") > 0;
    opt.mrf_budget = [=](int factor) {
      return make_budget(ev_seconds, iterations_given ? ev_iterations : mantis_fusion::middlebury_mrf_iterations(factor));
    };
    opt.run_mrf = !baselines_only;
    opt.crop = crop;
    opt.scenes = scenes;
    opt.factors = factors;
    auto report = mantis_fusion::evaluate_middlebury(dir, opt, [](const mantis_fusion::MiddleburyCase& c) {
      auto it = c.rmse.find("mrf");
      spdlog::info("{}: guided {:.3f} mrf {} ({:.2f} s, {} CG iterations)", mantis_fusion::MiddleburyReport::key(c),
                   c.rmse.at("guided"), it == c.rmse.end() ? std::string("-") : std::to_string(it->second),
                   c.mrf_seconds, c.mrf_cg_iterations);
    });
    if (json) {
      print_json(report);
    } else {
      print_table(report);
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
