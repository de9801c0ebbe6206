// pagmo's CMA-ES (Debian libpagmo-dev, the 2006 "classic", passive variant) behind the pipe
// protocol of ../shared/peers/cmaes/bench.py, so that the benchmark drives it like its other peers.
// Every fitness call is one "ASK 1"/"TELL f" exchange; "STOP" aborts evolve() by an exception.
// Solver CPU = process CPU minus the time spent waiting in the pipe exchanges. pagmo needs box
// bounds: [-1e3, 1e3]^n (the benchmark functions live in [-5, 5]^n), force_bounds off.
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include <cstdio>
#include <ctime>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Stop {};
double g_pipe_cpu = 0;
long g_evals = 0;

struct PipeProblem {
  unsigned n = 1;
  double bound = 1e3;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const double t0 = cpu_seconds();
    std::ostringstream os;
    os.precision(17);
    os << "ASK 1\n";
    for (std::size_t i = 0; i < x.size(); ++i) os << (i ? " " : "") << x[i];
    os << "\n";
    std::cout << os.str() << std::flush;
    std::string word;
    std::cin >> word;
    if (word == "STOP") {
      g_pipe_cpu += cpu_seconds() - t0;
      throw Stop{};
    }
    if (word != "TELL") {
      std::cerr << "pagmo_pipe: expected TELL, got " << word << "\n";
      std::exit(2);
    }
    std::string tok;
    std::cin >> tok;
    ++g_evals;
    g_pipe_cpu += cpu_seconds() - t0;
    return {std::strtod(tok.c_str(), nullptr)};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {pagmo::vector_double(n, -bound), pagmo::vector_double(n, bound)};
  }
};

}  // namespace

int main() {
  std::string word;
  unsigned n = 0;
  long seed = 0, maxevals = 0;
  int popsize = 0;
  std::cin >> word >> n >> seed >> maxevals >> popsize;
  std::vector<double> x0(n);
  std::cin >> word;
  for (auto& v : x0) std::cin >> v;
  double sigma0 = 0;
  std::cin >> word >> sigma0;
  const unsigned lambda =
      popsize > 0 ? static_cast<unsigned>(popsize) : 4u + static_cast<unsigned>(3 * std::log(n));
  PipeProblem pp;
  pp.n = n;
  const double t_start = cpu_seconds();
  long generations = 0;
  bool stopped = false;
  try {
    pagmo::problem prob{pp};
    // The initial population: λ copies of x0, so that pagmo's mean starts at x0. Their fitness is
    // evaluated by push_back (counted as evaluations, like pagmo users pay them).
    pagmo::population pop{prob};
    for (unsigned i = 0; i < lambda; ++i) pop.push_back(x0);
    // pagmo scales its step size by the bounds' width: sigma0 relative to 2e3.
    const unsigned gens = static_cast<unsigned>(maxevals / lambda + 1);
    pagmo::algorithm algo{pagmo::cmaes(gens, -1, -1, -1, -1, sigma0 / (2 * pp.bound), 0.0, 0.0,
                                       false, false, static_cast<unsigned>(seed))};
    pop = algo.evolve(pop);
  } catch (const Stop&) {
    stopped = true;
  }
  generations = g_evals / lambda;
  if (!stopped) std::cout << "END\n";
  std::cout << "STAT " << generations << " " << (cpu_seconds() - t_start - g_pipe_cpu) << "\n"
            << std::flush;
  return 0;
}
