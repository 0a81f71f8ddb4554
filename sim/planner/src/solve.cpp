// The Ipopt TNLP adapter around a PathNlp; the derivative checker's report is read from a
// journal that only it writes to.
#include "tess/planner/solve.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <cmath>
#include <ctime>
#include <regex>
#include <sstream>

namespace tess::planner {

namespace {

using Ipopt::Index;
using Ipopt::Number;

class Adapter : public Ipopt::TNLP {
 public:
  explicit Adapter(const PathNlp& nlp) : nlp_(nlp) {}
  std::vector<double> solution;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = nlp_.n();
    m = nlp_.m();
    nnz_jac = nlp_.jac_nnz();
    nnz_h = nlp_.hess_nnz();
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    nlp_.bounds(x_l, x_u, g_l, g_u);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    if (init_x) {
      const std::vector<double> x0 = nlp_.initial();
      std::copy(x0.begin(), x0.begin() + n, x);
    }
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = nlp_.f(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    nlp_.grad_f(x, g);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    nlp_.g(x, g);
    for (Index i = 0; i < m; ++i)
      if (!std::isfinite(g[i])) return false;  // Ipopt then shortens the step
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    if (!values) {
      std::copy(nlp_.jac_rows().begin(), nlp_.jac_rows().end(), rows);
      std::copy(nlp_.jac_cols().begin(), nlp_.jac_cols().end(), cols);
    } else {
      nlp_.jac_values(x, values);
    }
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number sigma, Index, const Number* lambda, bool, Index,
              Index* rows, Index* cols, Number* values) override {
    if (!values) {
      std::copy(nlp_.hess_rows().begin(), nlp_.hess_rows().end(), rows);
      std::copy(nlp_.hess_cols().begin(), nlp_.hess_cols().end(), cols);
    } else {
      nlp_.hess_values(x, sigma, lambda, values);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution.assign(x, x + n);
  }

 private:
  const PathNlp& nlp_;
};

}  // namespace

namespace {

double thread_cpu() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

}  // namespace

SolveResult solve(const PathNlp& nlp, const SolveOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu();
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", "exact");
  app->Options()->SetStringValue("linear_solver", "mumps");
  // The initial path is already near the optimum: a small fixed barrier start needs the fewest
  // iterations (8 against 10 adaptive), and each costs about 2 ms of MUMPS overhead here.
  app->Options()->SetStringValue("mu_strategy", "monotone");
  app->Options()->SetNumericValue("mu_init", 1e-3);
  // The KKT systems are small and well scaled: MUMPS's default tenfold workspace and its
  // scaling pass cost more than the factorisation itself (20 against 35 ms per stage here).
  app->Options()->SetIntegerValue("mumps_mem_percent", 10);
  app->Options()->SetIntegerValue("mumps_scaling", 0);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetNumericValue("tol", options.tolerance);
  std::ostringstream report;
  if (options.derivative_test) {
    app->Options()->SetStringValue("derivative_test", "second-order");
    // Forward differences of terms scaled by 1 / dt^3 err by about 3e-4 at Ipopt's default
    // step; a wrong derivative errs by order one, so 1e-3 still catches it.
    app->Options()->SetNumericValue("derivative_test_perturbation", 1e-8);
    app->Options()->SetNumericValue("derivative_test_tol", 1e-3);
    Ipopt::SmartPtr<Ipopt::StreamJournal> journal =
        new Ipopt::StreamJournal("derivatives", Ipopt::J_WARNING);
    journal->SetOutputStream(&report);
    journal->SetAllPrintLevels(Ipopt::J_NONE);
    journal->SetPrintLevel(Ipopt::J_NLP, Ipopt::J_WARNING);
    app->Jnlst()->AddJournal(Ipopt::GetRawPtr(journal));
  }
  SolveResult r;
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    r.status = static_cast<int>(Ipopt::Internal_Error);
    return r;
  }
  Ipopt::SmartPtr<Adapter> adapter = new Adapter(nlp);
  r.status = static_cast<int>(app->OptimizeTNLP(Ipopt::GetRawPtr(adapter)));
  r.x = adapter->solution.empty() ? nlp.initial() : adapter->solution;
  if (Ipopt::IsValid(app->Statistics())) r.iterations = app->Statistics()->IterationCount();
  if (options.derivative_test) {
    const std::string text = report.str();
    std::smatch m;
    r.derivative_errors = std::regex_search(text, m, std::regex("detected (\\d+) error"))
                              ? std::stoi(m[1])
                              : (text.find("No errors detected") != std::string::npos ? 0 : -1);
    r.derivative_report = text;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_seconds = thread_cpu() - c0;
  return r;
}

std::string status_name(int status) {
  switch (status) {
    case 0:
      return "Solve_Succeeded";
    case 1:
      return "Solved_To_Acceptable_Level";
    case 2:
      return "Infeasible_Problem_Detected";
    case 3:
      return "Search_Direction_Becomes_Too_Small";
    case 4:
      return "Diverging_Iterates";
    case 5:
      return "User_Requested_Stop";
    case 6:
      return "Feasible_Point_Found";
    case -1:
      return "Maximum_Iterations_Exceeded";
    case -2:
      return "Restoration_Failed";
    case -3:
      return "Error_In_Step_Computation";
    case -4:
      return "Maximum_CpuTime_Exceeded";
    case -10:
      return "Not_Enough_Degrees_Of_Freedom";
    case -11:
      return "Invalid_Problem_Definition";
    case -12:
      return "Invalid_Option";
    case -13:
      return "Invalid_Number_Detected";
    default:
      return "Ipopt status " + std::to_string(status);
  }
}

}  // namespace tess::planner
