#include "scenes/fill.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ctcr::scenes {

CavityProfile::CavityProfile(const Phantom& phantom, double column_m) {
  if (!(column_m > 0.0 && column_m <= phantom.cube_size_m() / 10.0))
    throw std::invalid_argument("CavityProfile: column_m " + std::to_string(column_m) +
                                " is out of range (0, " +
                                std::to_string(phantom.cube_size_m() / 10.0) + "] m");
  const Aabb box = phantom.CavityAabb();
  column_area_m2_ = column_m * column_m;
  bottom_z_ = 0.0;
  const int nx = static_cast<int>(std::ceil((box.hi.x() - box.lo.x()) / column_m));
  const int ny = static_cast<int>(std::ceil((box.hi.y() - box.lo.y()) / column_m));
  // Cell-centred columns over the cavity footprint, snapped to a grid through
  // the box's low corner; the last column may reach past the box, where the
  // cavity indicator is simply false.
  const double dz = column_m;
  const double z_floor = box.lo.z() - dz;
  constexpr int kBisections = 40;  // dz / 2^40: far below any length that matters
  constexpr double kJustBelowTop = 1e-12;  // m: the top face itself is air
  for (int ix = 0; ix < nx; ++ix) {
    for (int iy = 0; iy < ny; ++iy) {
      const double x = box.lo.x() + (ix + 0.5) * column_m;
      const double y = box.lo.y() + (iy + 0.5) * column_m;
      auto in = [&](double z) { return phantom.InCavity(Eigen::Vector3d(x, y, z)); };
      auto boundary = [&](double z_in_or_out_hi, double z_lo) {
        // Bisect the sign change between z_lo and z_hi.
        double a = z_lo, b = z_in_or_out_hi;
        const bool in_b = in(b);
        for (int s = 0; s < kBisections; ++s) {
          const double m = 0.5 * (a + b);
          (in(m) == in_b ? b : a) = m;
        }
        return 0.5 * (a + b);
      };
      double z = -kJustBelowTop;
      bool inside = in(z);
      double hi = 0.0;  // top of the current cavity interval
      while (z > z_floor) {
        const double zn = std::max(z - dz, z_floor);
        const bool in_n = in(zn);
        if (in_n != inside) {
          const double zb = boundary(z, zn);
          if (inside) {
            intervals_.push_back({zb, hi});
            bottom_z_ = std::min(bottom_z_, zb);
          } else {
            hi = zb;
          }
          inside = in_n;
        }
        z = zn;
      }
      if (inside) {  // cavity reaches the floor of the search (cannot, by Check())
        intervals_.push_back({z_floor, hi});
        bottom_z_ = std::min(bottom_z_, z_floor);
      }
    }
  }
}

double CavityProfile::VolumeBelow(double z_m) const {
  const double z = std::min(z_m, 0.0);
  double len = 0.0;
  for (const Interval& iv : intervals_) len += std::max(0.0, std::min(iv.hi, z) - iv.lo);
  return len * column_area_m2_;
}

double CavityProfile::LevelForVolume(double volume_m3) const {
  const double cap = Capacity();
  if (!(volume_m3 > 0.0 && volume_m3 <= cap))
    throw std::invalid_argument("FillLevelForVolume: volume " + std::to_string(volume_m3 * 1e6) +
                                " mL is out of range (0, " + std::to_string(cap * 1e6) +
                                "] mL, the cavity volume below the top face");
  double lo = bottom_z_, hi = 0.0;
  constexpr double kLevelTolerance = 1e-9;  // m
  while (hi - lo > kLevelTolerance) {
    const double m = 0.5 * (lo + hi);
    (VolumeBelow(m) < volume_m3 ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

double VolumeBelowLevel(const Phantom& phantom, double z_m) {
  return CavityProfile(phantom).VolumeBelow(z_m);
}

double FillLevelForVolume(const Phantom& phantom, double volume_m3) {
  return CavityProfile(phantom).LevelForVolume(volume_m3);
}

}  // namespace ctcr::scenes
