// Running engine work with the GIL released while Ctrl-C still works (docs/python.md).
//
// Python runs its signal handlers only in the main thread and only between bytecodes, so a
// render that holds the calling thread for minutes would ignore Ctrl-C until it ended. The
// work runs on a worker thread instead; the calling thread, with the GIL released, wakes
// every 50 ms, takes the GIL for PyErr_CheckSignals() and, when a handler raised
// (KeyboardInterrupt), sets `stop` (the render's FrameControl::stop: the frame ends within
// one batch of 128 samples per thread), waits for the worker and raises that exception.
#pragma once

#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <functional>
#include <future>
#include <thread>

namespace relray::python {

inline void run_released(const std::function<void()>& work, std::atomic<bool>& stop) {
  namespace py = pybind11;
  std::exception_ptr error;
  std::promise<void> finished;
  std::future<void> done = finished.get_future();
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        work();
      } catch (...) {
        error = std::current_exception();
      }
      finished.set_value();
    });
    while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) { // the exception stays set in this thread's state
        interrupted = true;
        stop.store(true);
        break;
      }
    }
    worker.join();
  }
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
}

} // namespace relray::python
