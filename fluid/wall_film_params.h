#pragma once
// Parameters of the wall film (fluid/wall_film.h). SI units; Serialize lists every
// field once for the YAML layer; this header includes no Eigen and no YAML code.

#include <string>

namespace ctcr::fluid {

struct WallFilmParams {
  // Parcels one particle spreads into; a parcel holds spacing^3 / this.
  int parcels_per_particle = 16;
  // The thickness kernel's support follows the parcels' spacing b = sqrt(volume / h):
  // R = kernel_spacings b, within [kernel_radius_m, max_kernel_radius_m]. A fixed R reads
  // at least one parcel's own share, volume W(0), however thin the film (17 um at 1 mm
  // for blood at 0.5 mm): the bowl's film read 18-40% thick with it.
  double kernel_spacings = 3.0;
  double kernel_radius_m = 1.0e-3;      // m, least support (and the grid's cell)
  double max_kernel_radius_m = 2.5e-3;  // m; a lone parcel then reads 2.8 um (blood, 0.5 mm)
  // Thickness a stranded particle spreads to, m (its parcels cover a disc of that area).
  double deposit_thickness_m = 5.0e-5;
  // A particle within one spacing of the wall and with at most this many neighbours within
  // the support radius joins the film. A monolayer on a floor has 8-12; a pool's edge 10+.
  int strand_max_neighbours = 4;
  // A film thicker than this, m, is liquid the lattice resolves: parcels_per_particle of
  // its parcels turn back into a particle. It also bounds the drainage speed (the
  // lubrication speed grows as h^2; 250 um of blood drains at 6 cm/s down a wall).
  double max_thickness_m = 2.5e-4;

  template <class A>
  void Serialize(A& a) {
    a("parcels_per_particle", parcels_per_particle, 1, 1024, "Film parcels per fluid particle");
    a("kernel_spacings", kernel_spacings, 1.5, 10.0, "Thickness kernel support / parcel spacing");
    a("kernel_radius_m", kernel_radius_m, 1.0e-5, 0.1, "Least support of the film's thickness kernel");
    a("max_kernel_radius_m", max_kernel_radius_m, 1.0e-5, 0.1, "Largest support of the film's thickness kernel");
    a("deposit_thickness_m", deposit_thickness_m, 1.0e-7, 1.0e-2,
      "Thickness a stranded particle spreads to");
    a("strand_max_neighbours", strand_max_neighbours, 0, 100,
      "A wall particle with at most this many neighbours joins the film");
    a("max_thickness_m", max_thickness_m, 1.0e-6, 1.0e-2, "A film thicker than this turns into particles");
  }

  /// Empty when consistent, else a message naming the keys.
  std::string Check() const {
    if (kernel_radius_m > max_kernel_radius_m) return "kernel_radius_m must not exceed max_kernel_radius_m";
    // A stranded particle joins only where it leaves the film under half of max_thickness_m.
    if (deposit_thickness_m >= 0.5 * max_thickness_m)
      return "deposit_thickness_m must be under half of max_thickness_m (a deposit would turn back into a particle)";
    return "";
  }
};

}  // namespace ctcr::fluid
