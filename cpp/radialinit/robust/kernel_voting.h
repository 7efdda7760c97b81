// Kernel voting for lambda (seed paper section 6, after Li and Hartley): the
// feasible real roots of K random minimal samples are treated as votes, smoothed
// with a Gaussian kernel of fixed width on a grid (1-D for single-lambda solvers,
// 2-D (lambda1, lambda2) otherwise), and lambda is taken at the highest peak,
// refined off the grid by mean shift on the same kernel density. The next highest
// separated local maxima are kept too: with noisy or contaminated samples the
// highest peak is not always the right one, and the caller can test each.
#pragma once

#include <cstdint>
#include <vector>

#include "radialinit/robust/epipolar_estimators.h"

namespace radialinit {

struct KernelVotingOptions {
  int num_samples = 100;     // K
  double bandwidth = 0.02;   // kernel standard deviation, normalized lambda units
  double grid_step = 0.0025; // density grid spacing, normalized lambda units
  int num_peaks = 3;         // local maxima handed on, highest first
};

// Vote density on the grid lo + step * i (axis 1: lambda1, axis 2: lambda2);
// n2 == 1 for single-lambda solvers. values is row-major (i1 * n2 + i2).
struct VoteDensity {
  int n1 = 0, n2 = 0;
  double lo = 0.0, step = 0.0;
  std::vector<double> values;
};

struct KernelVotingResult {
  bool success = false;
  double lambda1_n = 0.0, lambda2_n = 0.0;  // highest peak, normalized units
  std::vector<Eigen::Vector2d> peaks;       // up to num_peaks modes, highest first
  int num_samples = 0;
  std::vector<Eigen::Vector2d> roots;       // feasible roots, normalized units
  VoteDensity density;
};

KernelVotingResult kernel_vote(const SolverInfo& solver, const EpipolarProblem& problem,
                               const KernelVotingOptions& opt, std::uint64_t seed);

}  // namespace radialinit
