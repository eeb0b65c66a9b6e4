#pragma once
// Shared by the binding's files: keyword arguments as the Python layer (flyloc/__init__.py) passes
// them, library validate() sentences turned into InputError naming the keyword, progress callbacks
// that take the GIL. No estimation here: the binding fills the library's configurations and calls it.
#include <pybind11/pybind11.h>

#include <functional>
#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace flyloc::python {

namespace py = pybind11;

/// The keyword arguments of one call. flyloc/__init__.py passes every keyword of the public
/// function explicitly (its defaults are the only ones), None for "not given".
class Kwargs {
 public:
  Kwargs(std::string function, py::kwargs kwargs) : function_(std::move(function)), kwargs_(std::move(kwargs)) {}

  /// The function's name: the source of the InputErrors about its keywords.
  [[nodiscard]] const std::string& function() const { return function_; }
  /// The argument (py::none() when absent or None).
  [[nodiscard]] py::object get(const char* key);
  [[nodiscard]] bool given(const char* key) { return !get(key).is_none(); }
  /// The argument converted to T; empty when None. Throws InputError(function, 0, key, ...) when it
  /// does not convert.
  template <typename T>
  [[nodiscard]] std::optional<T> opt(const char* key) {
    const py::object v = get(key);
    if (v.is_none()) return std::nullopt;
    try {
      return v.cast<T>();
    } catch (const py::cast_error&) {
      throw_type(key, v);
    }
  }
  /// The argument converted to T; InputError when it is None.
  template <typename T>
  [[nodiscard]] T req(const char* key) {
    auto v = opt<T>(key);
    if (!v) missing(key);
    return *v;
  }
  /// A TypeError naming any keyword no get() asked for (a programming error in flyloc/__init__.py).
  void finish() const;

 private:
  [[noreturn]] void throw_type(const char* key, const py::object& v) const;
  [[noreturn]] void missing(const char* key) const;

  std::string function_;
  py::kwargs kwargs_;
  std::set<std::string> used_;
};

/// A library field as its validate() sentence names it, and the keyword that sets it.
struct FieldKeyword {
  std::string field, keyword;
};
/// Nothing when `problem` is empty; else throws InputError(source, 0, keyword, rest of the sentence)
/// for the longest field the sentence starts with, or InputError(source, 0, "", problem).
void check_valid(const std::string& problem, std::initializer_list<FieldKeyword> fields, const std::string& source);

/// A progress callback for a long library call made with the GIL released: it takes the GIL,
/// raises KeyboardInterrupt on Ctrl-C (by throwing py::error_already_set through the library
/// call) and calls `callback(done, total)` when it is not None. `callback` must outlive the call.
[[nodiscard]] std::function<void(int, int)> progress_of(const py::object& callback);

}  // namespace flyloc::python
