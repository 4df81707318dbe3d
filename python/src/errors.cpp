// Every library error reaches Python as the built-in exception a Python user expects, with the
// library's one-line message: files -> OSError, bad arguments -> ValueError, the memory guard ->
// MemoryError. CLI11's parse errors (a keyword out of range) are bad arguments.
#include <CLI/CLI.hpp>

#include "bindings.h"
#include "dasray/error.h"

namespace dasray::python {

void bind_errors(py::module_&) {
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
    } catch (const Error& e) {
      switch (e.kind()) {
        case ErrorKind::io:
        case ErrorKind::format: PyErr_SetString(PyExc_OSError, e.what()); return;
        case ErrorKind::memory: PyErr_SetString(PyExc_MemoryError, e.what()); return;
        case ErrorKind::argument:
        case ErrorKind::unsupported: PyErr_SetString(PyExc_ValueError, e.what()); return;
      }
      PyErr_SetString(PyExc_RuntimeError, e.what());
    } catch (const CLI::ParseError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::bad_alloc&) {
      PyErr_SetString(PyExc_MemoryError, "out of memory");
    }
  });
}

}  // namespace dasray::python
