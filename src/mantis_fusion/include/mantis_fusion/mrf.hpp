#pragma once
/// @file mrf.hpp
/// Super-resolution Markov random field for guided depth upsampling, after Diebel & Thrun,
/// "An application of Markov random fields to range sensing" (NIPS 2006), with robust penalties.
///
/// Unknown: a depth value x_p for every pixel p of the guide (high-resolution) raster.
/// Measurements: a low-resolution depth image z (NaN = missing) whose pixel j covers a scale x scale
/// block B_j of the guide raster (scale = 1: one measurement per guide pixel, e.g. a scanner's depth
/// registered to the camera). The energy is
///
///   E(x) = sum_j c_j H_dd( mean_{p in B_j} x_p - z_j )
///        + lambda * scale^e * sum_p sum_{dir in {u, v}} w_{p,dir} H_ds( x_{p-dir} - 2 x_p + x_{p+dir} )
///        [ + lambda_1 * scale^e1 * sum_p sum_{dir} f_{p,dir} H_d1( x_{p+dir} - x_p )   (optional, off by default) ]
///
/// with e = smoothness_scale_exponent, H_d the Huber penalty (quadratic below d, linear above), c_j the optional per-measurement
/// confidence, and w_{p,dir} an edge weight from the guide image that falls towards min_edge_weight
/// where the colour changes (computed on a bilateral-filtered guide), so that smoothing does not
/// cross colour edges. Second differences prefer
/// planar surfaces; the Huber penalty on them keeps depth discontinuities. Huber thresholds are
/// multiples of the measurement noise sigma (given, or estimated from the data), which makes the
/// defaults independent of the depth unit (metres or 8-bit disparity).
///
/// Minimisation: iteratively reweighted least squares (IRLS). Each outer iteration replaces every
/// Huber term by its quadratic majoriser at the current iterate and runs a few Jacobi-preconditioned
/// conjugate-gradient iterations on that quadratic, warm-started at the current iterate. Because the
/// majoriser touches E at the current iterate and CG decreases a convex quadratic monotonically, E
/// never increases (majorise-minimise); a floating-point safeguard rejects an outer step that would
/// raise E. The start is coarse-to-fine: the problem is solved on a pyramid whose coarsest level is the
/// measurement raster (missing values filled by push-pull interpolation), each level's result
/// carried to the next (twice finer) level by joint bilateral upsampling, ending at full scale.
/// The full-scale energy is what solve()/resume() report and what is guaranteed non-increasing.
///
/// Anytime and resumable: solve() and resume() take a budget (seconds and/or CG iterations) and
/// return when it is spent or when the energy has converged; resume() continues from the last
/// iterate. Budgets that are multiples of cg_iterations_per_reweight give exactly the iterates of
/// one long call; other budgets end an outer iteration early (still energy-decreasing).
///
/// A second energy model, MrfParams::Model::kAnisotropicTgv (off by default; the pipeline keeps the
/// model above): image-guided anisotropic total generalised variation (Ferstl et al., ICCV 2013) with
/// an auxiliary slope field, minimised by a preconditioned primal-dual (Chambolle-Pock) solver; see
/// MrfParams::model. Why primal-dual rather than IRLS for it: its two norms are (Huber-smoothed)
/// total-variation terms whose majorisers get stiff where the Huber width is small, which makes
/// IRLS + CG on the joint (u, w) system converge slowly; the primal-dual iteration handles them exactly
/// through projections, and the block-mean data term through a closed-form proximal map.

#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

namespace mantis_fusion {

/// Parameters of the MRF. Defaults are dimensionless (see noise_sigma); they are what the pipeline
/// (FusionNode, detection dataset generation) runs with and are kept fixed so that its output does not
/// change. The set tuned on the noisy-Middlebury benchmark is mantis_fusion::middlebury_mrf_params()
/// (middlebury.hpp): it switches the optional first-difference term on and lowers min_edge_weight.
struct MrfParams {
  /// Smoothness weight lambda (per guide pixel, multiplied by scale^smoothness_scale_exponent).
  double smoothness_weight = 10.0;
  /// The per-pixel smoothness weight is smoothness_weight * scale^smoothness_scale_exponent: 2 keeps
  /// the quadratic balance of curvature against block means independent of the factor; smaller
  /// values penalise depth steps less at large factors.
  double smoothness_scale_exponent = 1.0;
  /// Measurement noise standard deviation in input depth units; 0 = estimate it from the
  /// measurements (robust median absolute deviation of a high-pass residual).
  double noise_sigma = 0.0;
  /// Huber threshold of the data term, in units of noise_sigma.
  double data_huber = 10.0;
  /// Huber threshold of the second-difference term, in units of noise_sigma.
  double smooth_huber = 0.5;
  /// Colour difference (8-bit units, Euclidean over channels) at which the edge weight has
  /// fallen to exp(-1/2): w = exp(-(|I_p - I_{p-dir}|^2 + |I_p - I_{p+dir}|^2) / (2 edge_sigma^2)).
  double edge_sigma = 8.0;
  /// Spatial sigma (pixels, at each pyramid level) of a bilateral filter (colour sigma
  /// 2 * edge_sigma) applied to the guide before the edge weights are computed, so fine texture and
  /// sensor noise do not read as edges while strong colour edges stay sharp; 0 = none.
  double guide_blur_sigma = 1.5;
  /// Lower bound of the edge weight (keeps the system well posed across strong edges).
  double min_edge_weight = 0.01;
  /// Weight lambda_1 of an optional first-difference term (a mixed first/second-order prior; not TGV,
  /// which would add an auxiliary slope field):
  /// E += lambda_1 * scale^first_order_scale_exponent * sum_p sum_{dir} f_{p,dir} H_d1(x_{p+dir} - x_p), with
  /// f the colour-edge weight of the pixel pair (p, p+dir) (same edge_sigma / min_edge_weight law, on the
  /// pair's own colour difference). Second differences alone make a blurred ramp cheaper than a step
  /// (sum |x''| of a ramp of width L is 2S/L, of a step 2S); a first-difference term costs any
  /// monotone transition the same total variation S, so the edge weights decide where the step goes and
  /// steps snap to colour edges. 0 (default) = the pure second-order model.
  double first_order_weight = 0.0;
  /// Exponent of the scale in the per-pixel first-difference weight.
  double first_order_scale_exponent = 0.0;
  /// Huber threshold of the first-difference term, in units of noise_sigma.
  double first_order_huber = 0.5;
  /// Energy model and solver.
  ///  - kSecondOrderIrls (default, the pipeline's): the energy above, minimised by IRLS + Jacobi-PCG
  ///    (majorise-minimise: the energy never increases).
  ///  - kAnisotropicTgv: image-guided anisotropic total generalised variation of second order (after
  ///    Ferstl et al., ICCV 2013), with an auxiliary slope field w (two components per pixel), all in
  ///    units of the noise sigma (u' = u / sigma, z' = z / sigma):
  ///      E(u, w) = sum_j c_j lambda_j H_dd(mean_{B_j} u' - z'_j)
  ///              + alpha_1 sum_p H_eps(|S_p (grad u' - w)_p|) + alpha_0 sum_p H_eps(|grad w_p|)
  ///    with forward differences, |grad w| the Frobenius norm of the 2x2 Jacobian, H_eps the Huber
  ///    norm (|t| - eps/2 above eps, t^2 / (2 eps) below) and S_p = T_p^{1/2} = s_p n n^T + n_perp n_perp^T
  ///    an anisotropic tensor from the guide: n the direction of the colour gradient (Di Zenzo's colour
  ///    structure tensor on the bilateral-filtered guide, 8-bit / 255 units), s_p = max(tgv_tensor_min,
  ///    exp(-tgv_tensor_beta |grad I|^tgv_tensor_gamma)). Smoothing is cut only across a colour edge,
  ///    not along it. lambda_j = tgv_data_weight * scale^tgv_data_scale_exponent. The slope field makes
  ///    planes (constant w) free, so slanted surfaces come out without staircasing, while the
  ///    first-order coupling keeps steps at colour edges sharp.
  ///    Minimised by the first-order primal-dual algorithm of Chambolle & Pock (2011) with Pock &
  ///    Chambolle's diagonal preconditioning; the data term's proximal map is exact per measurement
  ///    block. It starts from the coarse-to-fine initialisation of the IRLS model (the fields above),
  ///    w = grad u. Primal-dual iterations count as "CG iterations" in budgets and status; the energy
  ///    is evaluated (and a trace point recorded) every cg_iterations_per_reweight iterations. The
  ///    energy is not monotone per iteration but converges (tested); solve/resume keep the whole
  ///    primal-dual state, so split budgets give exactly the iterates of one long call.
  enum class Model { kSecondOrderIrls, kAnisotropicTgv };
  Model model = Model::kSecondOrderIrls;
  /// alpha_1 of kAnisotropicTgv: weight of the first-order (gradient minus slope) term, per pixel.
  double tgv_alpha1 = 2.0;
  /// alpha_0 of kAnisotropicTgv: weight of the slope field's gradient, per pixel.
  double tgv_alpha0 = 40.0;
  /// Huber width eps of both TGV norms, in units of noise_sigma (per pixel).
  double tgv_huber = 0.05;
  /// Data weight lambda per measurement of kAnisotropicTgv (multiplied by scale^tgv_data_scale_exponent);
  /// the data term's Huber threshold is data_huber.
  double tgv_data_weight = 1.0;
  double tgv_data_scale_exponent = 0.0;
  /// Anisotropic tensor: across-edge weight exp(-beta |grad I|^gamma) (|grad I| in 8-bit/255 units),
  /// floored at tgv_tensor_min. Ferstl et al. use gamma 0.85 with beta 9; gamma = 2 with beta = 500 is
  /// the Gaussian law of the IRLS model's edge weights at edge_sigma = 8 (8-bit), which did better here.
  double tgv_tensor_beta = 500.0;
  double tgv_tensor_gamma = 2.0;
  double tgv_tensor_min = 0.005;
  /// kAnisotropicTgv: full-scale IRLS CG iterations of the second-order model run before the
  /// primal-dual solver starts (0 = start it right after the coarse-to-fine initialisation). They count
  /// in budgets and status like the primal-dual iterations; their trace points carry the second-order
  /// energy.
  long tgv_warm_start_iterations = 0;
  /// kAnisotropicTgv: primal-dual iterations between two energy evaluations (trace points, convergence test).
  int tgv_iterations_per_check = 50;
  /// Ratio of primal to dual step sizes of the primal-dual solver (dimensionless: multiplied by
  /// noise_sigma^2 internally); changes the speed of convergence (so the iterate after a fixed
  /// budget), not the minimiser.
  double tgv_step_ratio = 0.15;
  /// Conjugate-gradient iterations between two reweightings at full scale.
  int cg_iterations_per_reweight = 10;
  /// IRLS outer iterations on each coarser pyramid level (initialisation).
  int coarse_outer_iterations = 8;
  /// Converged when an outer iteration lowers the energy by less than this fraction.
  double convergence_tolerance = 1e-5;
  /// OpenMP threads used by the solver; 0 = OpenMP's default.
  int threads = 0;

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// How long solve()/resume() may run. Either limit may be left unbounded; it returns at the first
/// one reached (checked after every full-scale CG iteration and between coarse-level
/// reweightings), or earlier when converged.
struct MrfBudget {
  double max_seconds = std::numeric_limits<double>::infinity();
  long max_cg_iterations = std::numeric_limits<long>::max();

  static MrfBudget seconds(double s) { return MrfBudget{s, std::numeric_limits<long>::max()}; }
  static MrfBudget iterations(long n) { return MrfBudget{std::numeric_limits<double>::infinity(), n}; }
  static MrfBudget unlimited() { return MrfBudget{}; }
};

/// State after a solve()/resume() call. Counters are cumulative over the solver's life.
struct MrfStatus {
  bool converged = false;
  long cg_iterations = 0;    ///< CG iterations at full scale (all calls)
  long outer_iterations = 0; ///< IRLS reweightings at full scale (all calls)
  double seconds = 0.0;      ///< solver time (all calls, coarse levels included)
  double energy = 0.0;       ///< full-scale energy of the current iterate
};

/// One point of the anytime curve: recorded at every full-scale outer iteration.
struct MrfTrace {
  double seconds = 0.0;
  long cg_iterations = 0;
  double energy = 0.0;
};

class MrfSolver {
 public:
  /// @param depth low-resolution measurements, CV_32FC1 (NaN or inf = missing), input depth units.
  /// @param guide colour guide, CV_8UC3 or CV_8UC1, exactly (depth.cols * scale) x (depth.rows * scale).
  /// @param scale integer upsampling factor >= 1.
  /// @param confidence optional CV_32FC1 of depth's size, per-measurement weight >= 0 (0 = ignore).
  /// Throws std::invalid_argument naming the bad input.
  MrfSolver(const cv::Mat& depth, const cv::Mat& guide, int scale, const MrfParams& params = {},
            const cv::Mat& confidence = cv::Mat());
  ~MrfSolver();
  MrfSolver(const MrfSolver&) = delete;
  MrfSolver& operator=(const MrfSolver&) = delete;
  MrfSolver(MrfSolver&&) noexcept;
  MrfSolver& operator=(MrfSolver&&) noexcept;

  /// Starts from the coarse-to-fine initialisation (discarding any previous iterate) and runs.
  MrfStatus solve(const MrfBudget& budget);
  /// Continues from the last iterate (initialising first if solve() was never called).
  MrfStatus resume(const MrfBudget& budget);

  /// Current full-scale iterate, CV_32FC1 in input units (a copy). Empty before the first call.
  cv::Mat depth() const;
  /// Energy of an arbitrary full-scale depth image under this problem (CV_32FC1, guide size). For
  /// kAnisotropicTgv: with the solver's current slope field w (throws std::logic_error before the
  /// primal-dual solver has started).
  double energy(const cv::Mat& depth) const;
  /// Status of the current iterate.
  MrfStatus status() const;
  /// Anytime curve: one entry per full-scale outer iteration since the last solve().
  const std::vector<MrfTrace>& trace() const;
  /// Noise sigma used (given or estimated), input units.
  double noise_sigma() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One-call convenience: MrfSolver(depth, guide, scale, params, confidence).solve(budget).depth().
cv::Mat upsample_depth_mrf(const cv::Mat& depth, const cv::Mat& guide, int scale, const MrfParams& params = {},
                           const MrfBudget& budget = MrfBudget::unlimited(),
                           const cv::Mat& confidence = cv::Mat());

}  // namespace mantis_fusion
