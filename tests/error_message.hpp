// The message an expected exception carries, for the tests of every layer.
#pragma once
#include <catch2/catch.hpp>

#include <boost/core/demangle.hpp>

#include <stdexcept>
#include <string>
#include <typeinfo>

namespace armxfer_test {

// The message of the E that `f()` throws; fails the test when it throws none.
template <class E, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  FAIL("expected " << boost::core::demangle(typeid(E).name()));
  return {};
}

// The message of the std::invalid_argument that `f()` throws.
template <class F>
std::string invalid_argument_of(F&& f) {
  return message_of<std::invalid_argument>(f);
}

}  // namespace armxfer_test
