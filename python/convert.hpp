// Conversions shared by the binding files: triangle meshes <-> {"vertices": N x 3, "triangles": M x
// 3}.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "hemline/core/error.hpp"
#include "hemline/core/mesh.hpp"

namespace py = pybind11;

/// An integer array from any array-like without silent casts: floats must hold whole numbers and
/// every value must fit T (colour 300.7 or a triangle index 2³² is an error naming `what`, not 44
/// or 0). @throws hemline::InvalidArgument otherwise.
template <class T>
py::array_t<T, py::array::c_style> int_array(const py::handle& obj, const char* what) {
  const py::array a = py::array::ensure(obj);
  if (!a) throw hemline::InvalidArgument(std::string(what) + ": expected an array of integers");
  const char kind = a.dtype().kind();
  if (kind != 'b' && kind != 'i' && kind != 'u' && kind != 'f')
    throw hemline::InvalidArgument(std::string(what) + ": expected integers, got dtype " +
                                   std::string(py::str(a.dtype())));
  if (a.size() > 0 && kind != 'b') {
    const py::module_ np = py::module_::import("numpy");
    const py::array d = np.attr("asarray")(a, "float64");
    const double lo = static_cast<double>(std::numeric_limits<T>::min()),
                 hi = static_cast<double>(std::numeric_limits<T>::max());
    const double mn = np.attr("min")(d).cast<double>(), mx = np.attr("max")(d).cast<double>();
    if (kind == 'f' && !np.attr("all")(np.attr("equal")(d, np.attr("floor")(d))).cast<bool>())
      throw hemline::InvalidArgument(std::string(what) + ": values must be whole numbers");
    if (!(mn >= lo && mx <= hi))
      throw hemline::InvalidArgument(std::string(what) + ": values must lie in [" +
                                     std::to_string(static_cast<long long>(lo)) + ", " +
                                     std::to_string(static_cast<unsigned long long>(hi)) +
                                     "], got " + std::to_string(mn) + " … " + std::to_string(mx));
  }
  return py::array_t<T, py::array::c_style>::ensure(
      py::module_::import("numpy").attr("ascontiguousarray")(a, py::dtype::of<T>()));
}

/// The rows of an N x 3 array as points. @throws hemline::InvalidArgument naming `what` for
/// another shape.
std::vector<Eigen::Vector3d> points_from(
    py::array_t<double, py::array::c_style | py::array::forcecast> a, const char* what);
/// A JSON text as Python objects (json.loads).
py::object json_of(const std::string& s);

/// {"vertices": float64 N x 3, "triangles": int32 M x 3} (copies).
py::dict mesh_dict(const hemline::TriangleMesh& m);
/// The mesh of N x 3 vertices and M x 3 triangle indices.
/// @throws hemline::InvalidArgument on wrong shapes or an invalid mesh.
hemline::TriangleMesh mesh_from(py::array_t<double, py::array::c_style | py::array::forcecast> v,
                                const py::object& t);
