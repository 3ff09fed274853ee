# Tube set of Table I (ctcr-conventions.md). Lengths in mm, curvature in 1/mm,
# moduli in GPa. Load with ctcr::config::LoadYamlFile<ctcr::robot::TubeSet>.
inner:
  straight_length_mm: 80.1
  curved_length_mm: 58.9
  kappa_per_mm: 0.0066
  od_mm: 1.20
  id_mm: 0.80
  youngs_modulus_GPa: 58
  poisson_ratio: 0.3
  stroke_mm: 1000
middle:
  straight_length_mm: 33.5
  curved_length_mm: 48.5
  kappa_per_mm: 0.0087
  od_mm: 2.00
  id_mm: 1.80
  youngs_modulus_GPa: 58
  poisson_ratio: 0.3
  stroke_mm: 1000
outer:
  straight_length_mm: 42.0
  curved_length_mm: 0
  kappa_per_mm: 0
  od_mm: 3.04
  id_mm: 2.30
  youngs_modulus_GPa: 200
  poisson_ratio: 0.3
  stroke_mm: 1000
alpha_min_rad: -12.566370614359172
alpha_max_rad: 12.566370614359172
home_alpha_rad: [0, 0, 0]
home_beta_mm: [-40, -20, 0]
