// NumPy arguments of the Python module (python/CMakeLists.txt): the checks every array goes through and the arrays
// it returns. Points are (N, 3) float64, row-major — the kernel's n×3 batches — used in place when C-contiguous;
// faces are (M, 3) integer arrays. A wrong shape or dtype is a ValueError naming the argument and what was given.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ffd::python {

namespace py = pybind11;

/// An (N, 3) float64 batch, C-contiguous: the caller's array itself when it already is one, else a copy (a list, a
/// strided view). `array` keeps it alive while `data` is used.
struct PointsArg {
  py::array array;
  const double* data = nullptr;
  std::size_t n = 0;
};

/// `what` names the argument in messages ("map: points"). Throws py::value_error for another dtype than float64
/// (a float32 or integer array is refused, not converted: the caller says so with .astype), for a shape other than
/// (N, 3), or for something that is no array of numbers.
PointsArg points_arg(py::handle obj, const std::string& what);

/// An (N, 3) float64 C-contiguous writable array for results: `out` itself when given (checked like points_arg,
/// plus writable and C-contiguous, and N must be `n`), else a new array.
py::array_t<double> out_arg(py::handle out, std::size_t n, const std::string& what);

/// (M, 3) vertex indices: any integer dtype, each in 0..n_vertices-1.
std::vector<std::array<std::uint32_t, 3>> faces_arg(py::handle obj, std::size_t n_vertices, const std::string& what);

/// A new (N, 3) float64 array.
py::array_t<double> new_points(std::size_t n);

/// "(5, 2)" for messages.
std::string shape_text(const py::array& a);

}  // namespace ffd::python
