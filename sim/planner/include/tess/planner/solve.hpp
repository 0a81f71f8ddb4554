// Solving a PathNlp with Ipopt (exact Hessian, MUMPS, silent), optionally running Ipopt's own
// derivative checker and counting the errors it reports.
#pragma once
#include <string>
#include <vector>

#include "tess/planner/path_nlp.hpp"

namespace tess::planner {

struct SolveResult {
  std::vector<double> x;  // the final iterate
  int status = 0;         // Ipopt's ApplicationReturnStatus
  int iterations = 0;
  double seconds = 0;          // wall time of the solve
  double cpu_seconds = 0;      // this thread's CPU time in it (robust when the machine is shared)
  int derivative_errors = -1;  // errors Ipopt's derivative checker reported, -1 when not run
  std::string derivative_report;  // what the checker printed (warnings and above)
  bool ok() const { return status == 0 || status == 1; }  // solved, or to acceptable level
};

struct SolveOptions {
  int max_iterations = 200;
  double tolerance = 1e-4;  // Ipopt's tol; the constraints are normalised to order one
  bool derivative_test = false;
};

SolveResult solve(const PathNlp& nlp, const SolveOptions& options = {});

// Ipopt's name of a return status ("Solve_Succeeded", ...).
std::string status_name(int status);

}  // namespace tess::planner
