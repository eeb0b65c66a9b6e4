#include "common.hpp"

#include <fmt/format.h>

#include "flyloc/core/error.hpp"

namespace flyloc::python {

py::object Kwargs::get(const char* key) {
  used_.insert(key);
  if (!kwargs_.contains(key)) return py::none();
  return kwargs_[key];
}

void Kwargs::finish() const {
  for (const auto& [key, value] : kwargs_) {
    const auto name = key.cast<std::string>();
    if (!used_.count(name)) throw py::type_error(fmt::format("{}() got an unexpected keyword '{}'", function_, name));
  }
}

void Kwargs::throw_type(const char* key, const py::object& v) const {
  throw InputError(function_, 0, key,
                   fmt::format("has the wrong type ({})", py::str(py::type::of(v).attr("__name__")).cast<std::string>()));
}

void Kwargs::missing(const char* key) const { throw InputError(function_, 0, key, "must be given"); }

void check_valid(const std::string& problem, std::initializer_list<FieldKeyword> fields, const std::string& source) {
  if (problem.empty()) return;
  const FieldKeyword* best = nullptr;
  for (const FieldKeyword& f : fields) {
    const bool starts = problem.size() > f.field.size() && problem.compare(0, f.field.size(), f.field) == 0 &&
                        problem[f.field.size()] == ' ';
    if (starts && (!best || f.field.size() > best->field.size())) best = &f;
  }
  if (!best) throw InputError(source, 0, "", problem);
  throw InputError(source, 0, best->keyword, problem.substr(best->field.size() + 1));
}

std::function<void(int, int)> progress_of(const py::object& callback) {
  // A pointer, not a copy: library code may copy the std::function without the GIL.
  const py::object* cb = &callback;
  return [cb](int done, int total) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!cb->is_none()) (*cb)(done, total);
  };
}

}  // namespace flyloc::python
