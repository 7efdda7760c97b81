#include "radialinit/solvers/registry.h"

#include <stdexcept>

#include "radialinit/solvers/solvers.h"

namespace radialinit {

const std::vector<SolverInfo>& solver_table() {
  static const std::vector<SolverInfo> table = {
      // {name, num_points, least_squares, max_solutions, essential, single_lambda, fn, doc}
  };
  return table;
}

const SolverInfo& find_solver(const std::string& name) {
  for (const SolverInfo& s : solver_table())
    if (s.name == name) return s;
  std::string known;
  for (const SolverInfo& s : solver_table()) known += (known.empty() ? "" : ", ") + s.name;
  throw std::invalid_argument("unknown solver '" + name + "' (known: " + known + ")");
}

}  // namespace radialinit
