#pragma once
// A global operator-new trap for host tests: while a NoHeapScope is alive, every call to any
// replaceable operator new (or malloc through it) is counted. Tests assert the count is zero
// around the tick path. Combined with EIGEN_RUNTIME_NO_MALLOC (Eigen's own check) in test builds.
#include <cstddef>

namespace fj::test {

std::size_t heap_allocations_while_armed();

class NoHeapScope {
 public:
  NoHeapScope();
  ~NoHeapScope();
  NoHeapScope(const NoHeapScope&) = delete;
  NoHeapScope& operator=(const NoHeapScope&) = delete;
  // Allocations seen since this scope was opened.
  std::size_t allocations() const;

 private:
  std::size_t start_;
};

}  // namespace fj::test
