// Conversions shared by the binding files: triangle meshes <-> {"vertices": N x 3, "triangles": M x
// 3}.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "hemline/core/mesh.hpp"

namespace py = pybind11;

/// {"vertices": float64 N x 3, "triangles": int32 M x 3} (copies).
py::dict mesh_dict(const hemline::TriangleMesh& m);
/// The mesh of N x 3 vertices and M x 3 triangle indices.
/// @throws hemline::InvalidArgument on wrong shapes or an invalid mesh.
hemline::TriangleMesh mesh_from(py::array_t<double, py::array::c_style | py::array::forcecast> v,
                                py::array_t<int, py::array::c_style | py::array::forcecast> t);
