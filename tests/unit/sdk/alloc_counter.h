// Counts heap allocations of the test binary (global operator new is replaced in
// alloc_counter.cpp). Use AllocationScope to count the allocations made by the current thread.
#pragma once

#include <cstdint>

namespace facet_test {

uint64_t thread_allocation_count();

class AllocationScope {
 public:
  AllocationScope() : start_(thread_allocation_count()) {}
  uint64_t count() const { return thread_allocation_count() - start_; }

 private:
  uint64_t start_;
};

}  // namespace facet_test
