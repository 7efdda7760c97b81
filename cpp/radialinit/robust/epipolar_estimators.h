// RANSAC estimators for radial-distortion epipolar models (ransac.h interface).
// Both share the data, the scoring (Sampson distance in distorted pixels, MSAC or
// inlier counting) and the local optimisation; they differ in model generation:
//   SolverEstimator       any solver of the table, roots outside the feasible
//                          lambda interval dropped;
//   FixedLambdaEstimator  lambdas known (kernel voting): linear 8-point on lifted points.
#pragma once

#include <vector>

#include "radialinit/robust/epipolar_residual.h"
#include "radialinit/robust/refine_epipolar.h"
#include "radialinit/solvers/registry.h"

namespace radialinit {

// Feasible interval of lambda in normalized units (CONVENTIONS.md); to_n_i converts
// image i's lambda from solver units to normalized units ((s / f)^2 for E solvers).
struct LambdaFeasibility {
  double lo = -1.0, hi = 1.0;
  double to_n1 = 1.0, to_n2 = 1.0;
  bool contains(double lambda1, double lambda2) const {
    const double a = lambda1 * to_n1, b = lambda2 * to_n2;
    return a > lo && a < hi && b > lo && b < hi;
  }
};

struct EpipolarProblem {
  const Points2* x1 = nullptr;
  const Points2* x2 = nullptr;
  PixelScales scales;
  double threshold_px = 1.0;
  bool msac = true;  // false: score = number of outliers (plain RANSAC, the seed's tables)
  LambdaFeasibility feasibility;
  bool essential = false;
  LambdaMode lambda_mode = LambdaMode::kIndependent;
  int local_opt_iterations = 10;  // LM iterations per local optimisation step

  std::size_t size() const { return x1->size(); }
  double score(const EpipolarModel& m, std::size_t* num_inliers) const;
  std::vector<int> inliers(const EpipolarModel& m, double threshold_px) const;
  std::vector<int> inliers(const EpipolarModel& m) const { return inliers(m, threshold_px); }
  // Local optimisation (after Lebeda et al., LO-RANSAC revisited): robust LM (Cauchy
  // scale tau) on the inliers at a shrinking threshold 5, 3, 2, 1 tau, then
  // `final_rounds` more rounds at tau; each round runs `iterations` LM steps.
  // Kept only if the model stays finite and feasible.
  void local_optimize(EpipolarModel* m, LambdaMode mode, int iterations, int final_rounds) const;
  // Final refinement: local optimisation, then two rounds on the correspondences
  // within 3 sigma with a Cauchy scale of 2 sigma, sigma = 1.4826 median |r| over
  // those within 3 tau (at most tau). The tau-truncated rounds alone anchor the
  // estimate to the hypothesis and discard the tails of the true matches.
  void final_refine(EpipolarModel* m, LambdaMode mode, int iterations) const;
};

class SolverEstimator {
 public:
  using Model = EpipolarModel;
  SolverEstimator(const SolverInfo& solver, const EpipolarProblem& problem);
  int sample_size() const { return solver_.num_points; }
  std::size_t num_data() const { return problem_.size(); }
  void generate_models(const std::vector<int>& sample, std::vector<Model>* models);
  double score_model(const Model& m, std::size_t* num_inliers) const { return problem_.score(m, num_inliers); }
  void refine_model(Model* m) const {
    problem_.local_optimize(m, problem_.lambda_mode, problem_.local_opt_iterations, 0);
  }

 private:
  const SolverInfo& solver_;
  const EpipolarProblem& problem_;
  Points2 s1_, s2_;
  RadialSolutions solutions_;
};

class FixedLambdaEstimator {
 public:
  using Model = EpipolarModel;
  FixedLambdaEstimator(double lambda1, double lambda2, const EpipolarProblem& problem)
      : lambda1_(lambda1), lambda2_(lambda2), problem_(problem) {}
  int sample_size() const { return 8; }
  std::size_t num_data() const { return problem_.size(); }
  void generate_models(const std::vector<int>& sample, std::vector<Model>* models);
  double score_model(const Model& m, std::size_t* num_inliers) const { return problem_.score(m, num_inliers); }
  void refine_model(Model* m) const {
    problem_.local_optimize(m, LambdaMode::kFixed, problem_.local_opt_iterations, 0);
  }

 private:
  double lambda1_, lambda2_;
  const EpipolarProblem& problem_;
};

}  // namespace radialinit
