// Parallel work in forked worker processes (ODE's random seed is process-global, so worlds in
// separate processes keep results bit-exact whatever the number of workers).
// CONTRACT (see dataset.hpp's note).
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace tess::experiment {

// Runs work(i) for i in [0, items) in `jobs` forked processes (jobs <= 1: in this process) and
// returns the results in item order. Each result is a byte string the work function serialised.
// on_done(done) is called in the parent as results arrive. An exception in a worker is rethrown
// in the parent as std::runtime_error with the item and the worker's message. A worker that dies
// (signal, exit) is replaced by a new one that runs its item again, with a warning on stderr; a
// second death on the same item is a std::runtime_error naming the item, the worker's pid and how
// it died.
std::vector<std::string> parallel_map(int jobs, int items,
                                      const std::function<std::string(int item)>& work,
                                      const std::function<void(int done)>& on_done = {});

// The same, with on_result(item, result, done) given each result as it arrives.
using OnResult = std::function<void(int item, const std::string& result, int done)>;
std::vector<std::string> parallel_map_items(int jobs, int items,
                                            const std::function<std::string(int item)>& work,
                                            const OnResult& on_result);

int default_jobs();  // the number of cores

}  // namespace tess::experiment
