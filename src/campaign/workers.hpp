#pragma once
// The campaign layer's threads (montecarlo.cpp, sweep.cpp): work shared by
// an atomic counter over the calling thread and helpers. Which thread runs
// which item never changes a result, so a thread the system refuses only
// means fewer threads, never a lost campaign.

#include <functional>

namespace keepout::detail {

/// Runs work() on `threads` (>= 1) threads: the calling thread and helpers.
/// With report set, the calling thread instead calls report() about ten
/// times a second until it returns false, while `threads` helpers run work().
/// A helper the system refuses (std::system_error) is not started; when none
/// starts, the calling thread runs work() itself. Returns after every work()
/// has returned.
void runOnThreads(int threads, const std::function<void()>& work, const std::function<bool()>& report = {});

}  // namespace keepout::detail
