// proxima/core/fwd.hpp: the index type, the default scalar and the Eigen aliases used everywhere.
//
// Sizes known at compile time go in the type (Vec3, Vec9, Mat3...); Dynamic is kept for horizon- and
// sample-sized data (VecX, MatX, Mat3X).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <type_traits>

namespace proxima {

using Index = Eigen::Index;

template <class S, int R, int C = 1>
using Mat = Eigen::Matrix<S, R, C>;

// One alias a line:
// clang-format off
template <class S> using Vec2 = Eigen::Matrix<S, 2, 1>;
template <class S> using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S> using Vec4 = Eigen::Matrix<S, 4, 1>;
template <class S> using Vec6 = Eigen::Matrix<S, 6, 1>;
template <class S> using Vec9 = Eigen::Matrix<S, 9, 1>;  // centroidal state x = (c, cdot, L)
template <class S> using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S> using Mat6 = Eigen::Matrix<S, 6, 6>;
template <class S> using Mat9 = Eigen::Matrix<S, 9, 9>;
template <class S> using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <class S> using MatX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <class S> using Mat3X = Eigen::Matrix<S, 3, Eigen::Dynamic>;
template <class S> using Quat = Eigen::Quaternion<S>;
// clang-format on

using Vec3d = Vec3<double>;
using Mat3d = Mat3<double>;
using VecXd = VecX<double>;
using MatXd = MatX<double>;

/// The skew-symmetric matrix [v]x such that [v]x w = v x w.
template <class D>
Mat3<typename D::Scalar> skew(const Eigen::MatrixBase<D>& v) {
  using S = typename D::Scalar;
  Mat3<S> m;
  m << S(0), -v(2), v(1), v(2), S(0), -v(0), -v(1), v(0), S(0);
  return m;
}

/// The value of a scalar as a double: x itself for arithmetic types, x.value() for Eigen's
/// AutoDiffScalar (for checks and branches in code templated on the scalar).
template <class T>
double scalar_value(const T& x) {
  if constexpr (std::is_arithmetic<T>::value) {
    return double(x);
  } else {
    return double(x.value());
  }
}

}  // namespace proxima
