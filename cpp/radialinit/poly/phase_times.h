// Where a Gröbner solver spends its time, phase by phase (scripts/bench_phases.py,
// through radialinit._core.phase_profile). Each phase is a PhaseScope; it costs
// one thread-local test unless a PhaseTimes collects on this thread.
#pragma once

#include <array>
#include <chrono>

namespace radialinit::poly {

enum class Phase {
  kElimination,    // Gauss–Jordan elimination of the epipolar system, frame choice
  kChartRule,      // the pre-estimate that picks the chart(s)
  kReducedSystem,  // the equations in the remaining unknowns (Polynomial products)
  kFill,           // the template's coefficients
  kLU,             // LU on the E | R columns (sparse, then dense)
  kBasis,          // X_R, the basis selection's QR, the action matrix
  kEigenvalues,    // Hessenberg reduction and Francis QR
  kRootRecovery,   // the other unknowns at each real root (eigenvector or linear solve)
  kPolish,         // polishing, back-substitution, merging the solutions
  kCount
};

inline constexpr const char* kPhaseNames[] = {
    "elimination", "chart_rule", "reduced_system", "fill", "lu", "basis", "eigenvalues", "root_recovery",
    "polish"};
static_assert(sizeof(kPhaseNames) / sizeof(kPhaseNames[0]) == static_cast<int>(Phase::kCount));

struct PhaseTimes {
  std::array<double, static_cast<int>(Phase::kCount)> seconds{};
};

// The PhaseTimes collecting on this thread, or null (the default).
inline PhaseTimes*& collecting_phase_times() {
  static thread_local PhaseTimes* times = nullptr;
  return times;
}

// Adds its lifetime to `phase` of the collecting PhaseTimes, if any.
class PhaseScope {
 public:
  explicit PhaseScope(Phase phase) : times_(collecting_phase_times()), phase_(phase) {
    if (times_) start_ = Clock::now();
  }
  ~PhaseScope() {
    if (times_)
      times_->seconds[static_cast<int>(phase_)] += std::chrono::duration<double>(Clock::now() - start_).count();
  }
  PhaseScope(const PhaseScope&) = delete;
  PhaseScope& operator=(const PhaseScope&) = delete;

 private:
  using Clock = std::chrono::steady_clock;
  PhaseTimes* times_;
  Phase phase_;
  Clock::time_point start_;
};

}  // namespace radialinit::poly
