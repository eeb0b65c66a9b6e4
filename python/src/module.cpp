// The _flyloc extension: the library's entry points for flyloc/__init__.py (docs/python.md), and
// flyloc::InputError as the Python exception flyloc.InputError (a ValueError carrying source, line
// and field). Other C++ exceptions arrive as pybind11 maps them (std::exception: RuntimeError).
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "flyloc/core/error.hpp"

namespace py = pybind11;

namespace {
// flyloc.InputError; a new reference made at import and never released (the type lives as long as
// the interpreter). A global: exception translators are plain function pointers.
PyObject* g_input_error = nullptr;
}  // namespace

PYBIND11_MODULE(_flyloc, m) {
  m.doc() = "The compiled part of the flyloc package; use the functions of `flyloc` (docs/python.md).";
  // The class attributes are the defaults of an InputError raised from Python.
  py::dict defaults;
  defaults["source"] = "";
  defaults["line"] = 0;
  defaults["field"] = "";
  g_input_error = PyErr_NewExceptionWithDoc(
      "flyloc.InputError",
      "Bad input a user can fix, from a file or from an argument.\n\n"
      "Attributes:\n"
      "    source: the file, '<keyword>' for Python data given to that keyword, or the function whose\n"
      "            keyword is wrong ('localize'); '' if unknown.\n"
      "    line:   the 1-based line of the file, or row of an array; 0 when not about one line.\n"
      "    field:  the column, key or keyword; '' if none.\n"
      "str(error) reads like \"telemetry.csv:12: 'x_m': not a number: 'abc'\".",
      PyExc_ValueError, defaults.ptr());
  if (g_input_error == nullptr) throw py::error_already_set();
  m.attr("InputError") = py::reinterpret_borrow<py::object>(g_input_error);
  // Translators registered later are tried first: this one before pybind11's std::exception.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const flyloc::InputError& e) {
      const py::handle cls(g_input_error);
      py::object err = cls(e.what());
      err.attr("source") = e.source();
      err.attr("line") = e.line();
      err.attr("field") = e.field();
      PyErr_SetObject(g_input_error, err.ptr());
    }
  });
  m.attr("__version__") = FLYLOC_VERSION;
  flyloc::python::bind_io(m);
  flyloc::python::bind_localize(m);
  flyloc::python::bind_sim(m);
  flyloc::python::bind_eval(m);
  flyloc::python::bind_session(m);
  flyloc::python::bind_report(m);
}
