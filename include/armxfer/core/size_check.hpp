#pragma once
/// @file
/// @brief `ARMXFER_SIZE_CHECK_EQUAL`: a named compile-time size check whose diagnostic prints both
/// sizes.

/// Defines the class template `NAME<int Got, int Expected>`: instantiating it fails to compile
/// unless `Got == Expected`, with `MESSAGE` and the check's name, and the compiler prints both sizes
/// as its template arguments. `NAME<Got, Expected>::value` is true when they agree.
#define ARMXFER_SIZE_CHECK_EQUAL(NAME, MESSAGE)                               \
  template <int Got, int Expected>                                            \
  struct NAME {                                                               \
    static_assert(Got == Expected, MESSAGE "; see " #NAME "<Got, Expected>"); \
    static constexpr bool value = Got == Expected;                            \
  }
