#include "pipeline/core/parallel.h"

#include <exception>
#include <thread>
#include <vector>

namespace semexp {

void RunInParallel(int n, const std::function<void(int)>& body) {
  if (n <= 1) {
    body(0);
    return;
  }
  std::vector<std::exception_ptr> errors(static_cast<size_t>(n));
  auto run = [&](int t) {
    try {
      body(t);
    } catch (...) {
      errors[static_cast<size_t>(t)] = std::current_exception();
    }
  };
  {
    std::vector<std::jthread> workers;
    for (int t = 1; t < n; ++t) workers.emplace_back(run, t);
    run(0);
  }  // joined
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace semexp
