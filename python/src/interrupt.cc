// SPDX-License-Identifier: Apache-2.0
#include <chrono>
#include <exception>
#include <future>

#include "binding.h"

namespace p4pcal::python {

void Interruptible::RunErased(const std::function<void(const CancelFlag*)>& work) {
  CancelFlag cancel{false};
  PyObject *type = nullptr, *value = nullptr, *traceback = nullptr;  // the signal handler's exception
  std::exception_ptr failure;                                         // what `work` threw
  {
    py::gil_scoped_release release;
    std::future<void> done = std::async(std::launch::async, [&] { work(&cancel); });
    while (done.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
      if (cancel.load()) continue;  // stopping: wait for the library's next item
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {  // Ctrl-C (only the main thread sees signals; others never stop)
        PyErr_Fetch(&type, &value, &traceback);
        cancel.store(true);
      }
    }
    try {
      done.get();
    } catch (...) {
      failure = std::current_exception();
    }
  }
  if (type != nullptr) {  // the interrupt wins over what the stopped call made of it
    PyErr_Restore(type, value, traceback);
    throw py::error_already_set();
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace p4pcal::python
