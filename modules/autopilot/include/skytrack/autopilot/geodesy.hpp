#pragma once
// Local NED offsets to latitude, longitude and altitude around a geodetic origin (home), as MAVLink's
// global messages need them. Flat-earth (equirectangular) approximation on the WGS-84 equatorial radius:
// centimetre-accurate within a few kilometres of the origin, which is where a follow job flies.

#include <cmath>

#include "skytrack/core/geometry.hpp"

namespace skytrack::autopilot {

inline constexpr double kEarthRadiusM = 6378137.0;

// origin = (latitude deg, longitude deg, altitude m); d_ned_m from the origin; returns the same triple.
inline Vec3 lat_lon_alt_from_ned(const Vec3& origin, const Vec3& d_ned_m) {
  const double deg = M_PI / 180.0;
  const double lat0 = origin.x() * deg;
  return Vec3(origin.x() + d_ned_m.x() / kEarthRadiusM / deg,
              origin.y() + d_ned_m.y() / (kEarthRadiusM * std::cos(lat0)) / deg, origin.z() - d_ned_m.z());
}

}  // namespace skytrack::autopilot
