#include "fchps/framework/interrupt.hpp"

#include <atomic>

namespace fchps {

namespace {
std::atomic<bool> requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "a signal handler may only touch lock-free atomics");
}  // namespace

void request_stop() { requested.store(true, std::memory_order_relaxed); }
bool stop_requested() { return requested.load(std::memory_order_relaxed); }
void clear_stop_request() { requested.store(false, std::memory_order_relaxed); }

}  // namespace fchps
