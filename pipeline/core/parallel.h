#pragma once

#include <functional>

namespace semexp {

// Runs body(t) for t = 0 .. n-1 at once: t = 0 on the calling thread, the others on threads of
// their own, joined before it returns. An exception thrown by any body is rethrown here (the one
// of the smallest t) after all have finished. n <= 1 runs body(0) alone.
void RunInParallel(int n, const std::function<void(int)>& body);

}  // namespace semexp
