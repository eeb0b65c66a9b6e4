#pragma once
// The parts of the _flyloc extension, each defined in its own file and registered by module.cpp.
#include <pybind11/pybind11.h>

namespace flyloc::python {

namespace py = pybind11;
void bind_io(py::module_& m);        // bind_io.cpp: the readers
void bind_localize(py::module_& m);  // bind_localize.cpp: localize
void bind_sim(py::module_& m);       // bind_sim.cpp: simulate, crlb
void bind_eval(py::module_& m);      // bind_eval.cpp: the evaluations
void bind_session(py::module_& m);   // bind_session.cpp: Session, a run frame by frame
void bind_report(py::module_& m);    // bind_report.cpp: the localization report

}  // namespace flyloc::python
