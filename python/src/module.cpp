// The Python module `ffd` (python/CMakeLists.txt; README "Python"): its errors and the registration of its parts.
// Every kernel call runs with the GIL released (stack.cpp, solids.cpp); the kernel's TBB workers never touch Python.
#include "module.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/kernel/bernstein/simd.hpp"
#include "ffd/solids/core/validity.hpp"

#include <pybind11/stl.h>

namespace ffd::python {

namespace {

// The exception classes, created once at import and kept for the life of the interpreter.
py::handle g_error, g_invalid_input, g_invalid_result;

py::handle new_class(py::module_& m, const char* name, py::handle bases, const char* doc) {
  const std::string full = std::string("ffd.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(full.c_str(), doc, bases.ptr(), nullptr);
  if (cls == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(cls));  // the module holds a reference; ours is the creation's
  return py::handle(cls);
}

void raise(int code, const std::string& message, const std::string& file, long line, const std::optional<report::Json>& rep) {
  static const char* const kKinds[] = {"ok", "invalid_input", "usage", "invalid_result"};
  py::handle cls = code == 3 ? g_invalid_result : g_invalid_input;
  py::object exc = cls(message);
  exc.attr("code") = code;
  exc.attr("kind") = code >= 0 && code <= 3 ? kKinds[code] : "error";
  exc.attr("file") = file.empty() ? py::object(py::none()) : py::object(py::str(file));
  exc.attr("line") = line > 0 ? py::object(py::int_(line)) : py::object(py::none());
  exc.attr("report") = rep ? to_python(*rep) : py::object(py::none());
  PyErr_SetObject(cls.ptr(), exc.ptr());
}

}  // namespace

py::object to_python(const report::Json& j) {
  // Through the JSON text: the numbers are exactly those the program prints (round-trip), null is None.
  // Kept for the life of the interpreter (a static py::object would be released after it is gone).
  static const py::handle loads = py::object(py::module_::import("json").attr("loads")).release();
  return loads(j.dump());
}

}  // namespace ffd::python

PYBIND11_MODULE(ffd, m) {
  using namespace ffd::python;
  namespace bz = ffd::kernel::bernstein;
  m.doc() = "Free-form deformation of solids with certified validity and exact mass properties (README \"Python\").";

  g_error = new_class(m, "Error", PyExc_Exception, "An ffd failure: code (exit code of the ffd program), kind, file, line, report.");
  g_invalid_input =
      new_class(m, "InvalidInput", py::make_tuple(g_error, py::handle(PyExc_ValueError)), "Invalid input (the program's exit 1).");
  g_invalid_result = new_class(m, "InvalidResult", py::make_tuple(g_error),
                               "The request is well-formed but the result would be invalid (the program's exit 3).");
  for (py::handle cls : {g_error, g_invalid_input, g_invalid_result}) {
    cls.attr("code") = 1;
    cls.attr("kind") = "invalid_input";
    cls.attr("file") = py::none();
    cls.attr("line") = py::none();
    cls.attr("report") = py::none();
  }
  g_invalid_result.attr("code") = 3;
  g_invalid_result.attr("kind") = "invalid_result";

  // The program's catch clauses (cli/main.cpp), as Python exceptions with the same messages.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Failure& e) {
      raise(e.code(), e.what(), "", 0, e.report());
    } catch (const ffd::io::ParseError& e) {
      raise(1, e.what(), e.path(), e.line(), std::nullopt);
    } catch (const ffd::io::IoError& e) {
      raise(1, e.what(), e.path(), 0, std::nullopt);
    } catch (const ffd::kernel::InvalidArgument& e) {
      raise(1, std::string("invalid input: ") + e.what(), "", 0, std::nullopt);
    } catch (const ffd::solids::InvalidDeformation& e) {
      raise(3, e.what(), "", 0, std::nullopt);
    }
  });

  m.attr("__version__") = FFD_VERSION;
  m.def("simd_target", [] { return bz::simd_target(); },
        "The SIMD target the evaluation core runs on (docs/simd.md; FFD_SIMD forces a lower one).");
  m.def("supported_simd_targets", [] { return bz::supported_simd_targets(); });

  register_stack(m);
  register_solids(m);
}
