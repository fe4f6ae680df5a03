#include "arrays.hpp"

#include <array>

namespace ffd::python {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

namespace {

py::array as_array(py::handle obj, const std::string& what, const char* expected) {
  if (py::isinstance<py::array>(obj)) return py::reinterpret_borrow<py::array>(obj);
  try {
    // A list or tuple of rows: NumPy's own conversion (numbers only, rows of one length).
    return py::module_::import("numpy").attr("asarray")(obj, "float64").cast<py::array>();
  } catch (const py::error_already_set&) {
    throw py::value_error(what + " must be " + expected + "; got " + py::str(py::type::of(obj)).cast<std::string>() +
                          " that is no array of numbers");
  }
}

void check_n3(const py::array& a, const std::string& what, const char* expected) {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(what + " must be " + expected + "; got shape " + shape_text(a));
}

}  // namespace

PointsArg points_arg(py::handle obj, const std::string& what) {
  constexpr const char* kExpected = "an (N, 3) float64 array";
  py::array a = as_array(obj, what, kExpected);
  if (!py::isinstance<py::array_t<double>>(a))
    throw py::value_error(what + " must be " + std::string(kExpected) + "; got dtype " +
                          py::str(a.dtype()).cast<std::string>() + " (convert with .astype(numpy.float64))");
  check_n3(a, what, kExpected);
  PointsArg p;
  // No copy when the array is C-contiguous already; a strided view is made contiguous once.
  p.array = py::array_t<double, py::array::c_style>::ensure(a);
  if (!p.array) throw py::value_error(what + ": cannot read it as a contiguous float64 array");
  p.data = static_cast<const double*>(p.array.data());
  p.n = static_cast<std::size_t>(a.shape(0));
  return p;
}

py::array_t<double> out_arg(py::handle out, std::size_t n, const std::string& what) {
  if (out.is_none()) return new_points(n);
  if (!py::isinstance<py::array>(out)) throw py::value_error(what + " must be an (N, 3) float64 array");
  py::array a = py::reinterpret_borrow<py::array>(out);
  if (!py::isinstance<py::array_t<double>>(a))
    throw py::value_error(what + " must be an (N, 3) float64 array; got dtype " + py::str(a.dtype()).cast<std::string>());
  check_n3(a, what, "an (N, 3) float64 array");
  if (static_cast<std::size_t>(a.shape(0)) != n)
    throw py::value_error(what + " has " + std::to_string(a.shape(0)) + " rows for " + std::to_string(n) + " points");
  if (!(a.flags() & py::array::c_style)) throw py::value_error(what + " must be C-contiguous");
  if (!a.writeable()) throw py::value_error(what + " is read-only");
  return py::reinterpret_borrow<py::array_t<double>>(out);
}

std::vector<std::array<std::uint32_t, 3>> faces_arg(py::handle obj, std::size_t n_vertices, const std::string& what) {
  constexpr const char* kExpected = "an (M, 3) integer array of vertex indices";
  py::array a;
  if (py::isinstance<py::array>(obj)) {
    a = py::reinterpret_borrow<py::array>(obj);
  } else {
    try {
      a = py::module_::import("numpy").attr("asarray")(obj).cast<py::array>();
    } catch (const py::error_already_set&) {
      throw py::value_error(what + " must be " + std::string(kExpected));
    }
  }
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw py::value_error(what + " must be " + std::string(kExpected) + "; got dtype " + py::str(a.dtype()).cast<std::string>());
  check_n3(a, what, kExpected);
  auto idx = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  const std::int64_t* d = idx.data();
  const std::size_t m = static_cast<std::size_t>(a.shape(0));
  std::vector<std::array<std::uint32_t, 3>> faces(m);
  for (std::size_t f = 0; f < m; ++f)
    for (int c = 0; c < 3; ++c) {
      const std::int64_t v = d[3 * f + c];
      if (v < 0 || static_cast<std::uint64_t>(v) >= n_vertices)
        throw py::value_error(what + ": face " + std::to_string(f) + " refers to vertex " + std::to_string(v) + "; there are " +
                              std::to_string(n_vertices) + " vertices, indices from 0");
      faces[f][c] = static_cast<std::uint32_t>(v);
    }
  return faces;
}

py::array_t<double> new_points(std::size_t n) {
  return py::array_t<double>({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(3)});
}

}  // namespace ffd::python
