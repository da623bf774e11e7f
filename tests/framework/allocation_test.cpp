// The hot path (residual, AD Jacobian) must not touch the heap.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "fchps/framework/assembly.hpp"
#include "support.hpp"
#include "fchps/systems/circuits.hpp"

// A replacement operator new that counts while `counting` is set (GCC's
// mismatched-new-delete warning does not understand replacement pairs).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<long> allocations{0};
thread_local bool counting = false;
}  // namespace

void* operator new(std::size_t size) {
  if (counting) ++allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace fchps {
namespace {

TEST(HotPath, TheCounterSeesAllocations) {
  allocations = 0;
  counting = true;
  static std::vector<double>* volatile sink = nullptr;  // volatile: the pair cannot be elided
  sink = new std::vector<double>(100);
  counting = false;
  delete sink;
  EXPECT_GE(allocations.load(), 2);
}

TEST(HotPath, ResidualJacobianAndMassMatrixDoNotAllocate) {
  for (const auto& name : testing::all_targets()) {
    SCOPED_TRACE(name);
    auto model = std::move(testing::prepare(name).build.model);
    Assembly a(*model);
    std::vector<double> y(a.size(), 0.5), yp(a.size(), 0.1), r(a.size()), ones(a.size(), 1.0),
        cj(a.size(), 20.0), values(a.pattern().nnz());
    allocations = 0;
    counting = true;
    for (int k = 0; k < 10; ++k) {
      a.residual(0.1, y.data(), yp.data(), r.data());
      a.jacobian(0.1, y.data(), yp.data(), ones.data(), cj.data(), values.data());
      a.mass_matrix(0.1, y.data(), yp.data(), values.data());
    }
    counting = false;
    EXPECT_EQ(allocations.load(), 0);
  }
}

}  // namespace
}  // namespace fchps
