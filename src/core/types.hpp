#pragma once
// Basic numeric types shared by every module. SI units throughout.

#include <Eigen/Core>
#include <cstdint>

namespace tubebed {

using Real = double;
using Vec3 = Eigen::Matrix<Real, 3, 1>;
using GlobalId = std::int64_t; // particle ids and global cell indices
using LocalIndex = std::int32_t;

namespace constants {
inline constexpr Real pi = 3.14159265358979323846;
} // namespace constants

} // namespace tubebed
