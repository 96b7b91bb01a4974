#pragma once
// Included FIRST by every tests/nn/*.cpp (so that all of test_nn's translation units see the same
// Eigen configuration): Eigen's run-time allocation guard, with `eigen_assert` always on (also in
// Release builds). A heap allocation while `Eigen::internal::set_is_malloc_allowed(false)` is in
// force is counted (not fatal), so tests can assert that the count stays zero; any other failed
// Eigen assertion aborts with its location.
//
// GCC 12.1/12.2 with -march=native on AVX-512 machines warns "'__Y' may be used uninitialized"
// inside its own <avx512fintrin.h> wherever Eigen's double-precision packets are inlined (GCC bug
// 105593, fixed in 12.3): a false positive in a system header that -isystem does not silence
// because it is reported after inlining. It is silenced here, for the tests only.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12 && __GNUC_MINOR__ < 3
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace armxfer_test {

inline long& eigen_heap_allocations() {
  static long count = 0;
  return count;
}

inline void eigen_assert_failed(const char* condition, const char* file, int line) {
  if (std::strstr(condition, "heap allocation is forbidden") != nullptr) {
    ++eigen_heap_allocations();
    return;
  }
  std::fprintf(stderr, "%s:%d: Eigen assertion failed: %s\n", file, line, condition);
  std::abort();
}

}  // namespace armxfer_test

#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x) \
  ((x) ? static_cast<void>(0) : ::armxfer_test::eigen_assert_failed(#x, __FILE__, __LINE__))

#include <Eigen/Core>
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>

namespace armxfer_test {

/// A matrix of standard normal draws from `rng`, filled column by column.
inline Eigen::MatrixXd normal_matrix(armxfer::Index rows, armxfer::Index cols, armxfer::Rng& rng) {
  Eigen::MatrixXd m(rows, cols);
  for (armxfer::Index j = 0; j < cols; ++j) {
    for (armxfer::Index i = 0; i < rows; ++i) m(i, j) = rng.normal<double>();
  }
  return m;
}

/// Counts Eigen heap allocations while alive (allocations forbidden inside its scope).
class NoMallocScope {
 public:
  NoMallocScope() : start_(eigen_heap_allocations()) { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMallocScope() { Eigen::internal::set_is_malloc_allowed(true); }
  NoMallocScope(const NoMallocScope&) = delete;
  NoMallocScope& operator=(const NoMallocScope&) = delete;
  [[nodiscard]] long allocations() const { return eigen_heap_allocations() - start_; }

 private:
  long start_;
};

}  // namespace armxfer_test
