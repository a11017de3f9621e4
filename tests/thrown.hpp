// The exception of type E that f throws, or nothing: a test asserts on it instead of writing its own try/catch.
#pragma once
#include <optional>

template <class E, class F>
std::optional<E> thrown(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e;
  }
  return std::nullopt;
}
