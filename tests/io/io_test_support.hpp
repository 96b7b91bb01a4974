// Helpers shared by the io tests.
#pragma once
#include <armxfer/core/error.hpp>

#include <catch2/catch.hpp>

#include <string>

namespace io_test {

// The message of the armxfer::FormatError that `f()` throws; fails the test when it throws none.
template <class F>
std::string format_error_of(F&& f) {
  try {
    f();
  } catch (const armxfer::FormatError& e) {
    return e.what();
  }
  FAIL("expected armxfer::FormatError");
  return {};
}

}  // namespace io_test
