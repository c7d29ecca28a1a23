#include "workers.hpp"

#include <algorithm>
#include <chrono>
#include <system_error>
#include <thread>
#include <vector>

namespace keepout::detail {

void runOnThreads(int threads, const std::function<void()>& work, const std::function<bool()>& report) {
  const int helpers = std::max(1, threads) - (report ? 0 : 1);
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(std::max(0, helpers)));
  for (int t = 0; t < helpers; ++t) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // the system's thread limit: the threads already started share the work
    }
  }
  if (report && !pool.empty()) {
    while (report()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  } else {
    work();
  }
  for (std::thread& t : pool) t.join();
}

}  // namespace keepout::detail
