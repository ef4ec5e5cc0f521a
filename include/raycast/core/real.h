#pragma once
// The scalar type of every geometric and colour computation. Double by default:
// the course conventions are pinned in double precision. The CMake option
// RAYCAST_REAL=float builds the same program in single precision.

namespace raycast {

#if defined(RAYCAST_REAL_FLOAT)
using Real = float;
#else
using Real = double;
#endif

inline constexpr Real kPi = Real(3.14159265358979323846);

inline constexpr Real degreesToRadians(Real degrees) { return degrees * (kPi / Real(180)); }

}  // namespace raycast
