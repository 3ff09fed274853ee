#pragma once
// Liquid fill of a phantom's cavities: the volume below a level and the level
// that holds a given volume. Integrated numerically over the SDF: the cube's
// top is cut into columns, each column's cavity intervals found by sampling
// and bisection, so a level query is a cheap sum.

#include <vector>

#include "scenes/phantom.h"

namespace ctcr::scenes {

class CavityProfile {
 public:
  /// `column_m`: column width, m (0.2 mm keeps the volume within ~0.2% for mm-sized cavities).
  /// @throws std::invalid_argument if column_m is not in (0, cube/10].
  explicit CavityProfile(const Phantom& phantom, double column_m = 0.2e-3);

  /// Cavity volume below height z (frame P), m^3; z above the top face counts as 0.
  double VolumeBelow(double z_m) const;
  /// Cavity volume below the top face, m^3: the most the phantom holds.
  double Capacity() const { return VolumeBelow(0.0); }
  /// Height z in frame P, m, whose cavity volume below equals volume_m3 (to 1e-9 m).
  /// @throws std::invalid_argument if volume_m3 <= 0 or exceeds Capacity().
  double LevelForVolume(double volume_m3) const;
  /// Lowest cavity point, m.
  double BottomZ() const { return bottom_z_; }

 private:
  struct Interval { double lo, hi; };
  std::vector<Interval> intervals_;  // cavity z ranges of all columns
  double column_area_m2_ = 0.0;
  double bottom_z_ = 0.0;
};

/// Cavity volume below level z (frame P), m^3.
double VolumeBelowLevel(const Phantom& phantom, double z_m);
/// Level z (frame P), m, at which the cavities hold volume_m3.
/// @throws std::invalid_argument if the volume does not fit below the top face.
double FillLevelForVolume(const Phantom& phantom, double volume_m3);

}  // namespace ctcr::scenes
