// Independent work run at once: every task runs to its end (a failing one neither stops the others nor loses
// its error) and the first error, in the order the tasks are given, is rethrown once all are done. The
// embedding, the extraction and validation overlap their steps this way (tbb::parallel_invoke underneath).
#pragma once

#include <tbb/parallel_invoke.h>

#include <cstddef>
#include <exception>
#include <utility>

namespace hwm {

namespace parallel_detail {
template <std::size_t... I, class... F>
void invoke_catching(std::exception_ptr* errors, std::index_sequence<I...>, F&... tasks) {
  tbb::parallel_invoke([&] {
    try {
      tasks();
    } catch (...) {
      errors[I] = std::current_exception();
    }
  }...);
}
}  // namespace parallel_detail

// Two or more tasks; rethrows the first task's error, else the second's, and so on.
template <class... F>
void run_beside(F&&... tasks) {
  static_assert(sizeof...(F) >= 2, "run_beside takes two tasks or more");
  std::exception_ptr errors[sizeof...(F)];
  parallel_detail::invoke_catching(errors, std::index_sequence_for<F...>{}, tasks...);
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace hwm
