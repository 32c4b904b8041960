// numpy <-> Eigen conventions shared by the bindings: quaternions [x, y, z, w], per-item
// vectors as rows ((N, 3) in Python, 3 x N in C++), and size checks that name the field.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <sstream>
#include <string>

#include "spidar/model/robot_description.hpp"

namespace spidar::python {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

inline Eigen::Vector3d vector3(const Eigen::VectorXd& v, const char* field) {
  if (v.size() != 3) {
    std::ostringstream os;
    os << field << " must have 3 elements, got " << v.size();
    throw ModelError(os.str());
  }
  return v;
}

inline Eigen::Quaterniond quaternion_xyzw(const Eigen::VectorXd& v, const char* field) {
  if (v.size() != 4) {
    std::ostringstream os;
    os << field << " must be a quaternion [x, y, z, w] (4 elements), got " << v.size();
    throw ModelError(os.str());
  }
  if (!v.allFinite() || v.norm() < 1e-9)
    throw ModelError(std::string(field) + " must be a finite, non-zero quaternion [x, y, z, w]");
  return Eigen::Quaterniond(v[3], v[0], v[1], v[2]).normalized();
}

inline Eigen::Vector4d to_xyzw(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }

/// (3, N) column-per-item -> (N, 3) row-per-item for Python.
inline RowMatrix rows(const Eigen::Matrix3Xd& m) { return m.transpose(); }

/// (N, 3) from Python -> 3 x N, checking the shape.
inline Eigen::Matrix3Xd columns(const RowMatrix& m, Eigen::Index n, const char* field) {
  if (m.rows() != n || m.cols() != 3) {
    std::ostringstream os;
    os << field << " must have shape (" << n << ", 3), got (" << m.rows() << ", " << m.cols() << ")";
    throw ModelError(os.str());
  }
  return m.transpose();
}

}  // namespace spidar::python
