#pragma once
// Constants shared by the library and its tests (one definition each, so that the files of a unity
// source do not each bring their own).
#include <limits>

namespace amcgen {

inline constexpr double kEps = std::numeric_limits<double>::epsilon();   ///< unit roundoff times 2, 2^-52
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kPi = 3.14159265358979323846;                      ///< the double nearest pi

}  // namespace amcgen
