// Helpers shared by the io tests.
#pragma once
#include "../error_message.hpp"

#include <armxfer/core/error.hpp>

#include <string>

namespace io_test {

// The message of the armxfer::FormatError that `f()` throws; fails the test when it throws none.
template <class F>
std::string format_error_of(F&& f) {
  return armxfer_test::message_of<armxfer::FormatError>(f);
}

}  // namespace io_test
