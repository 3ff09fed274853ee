# Table .
include:
  - "ow!.yaml# The coarse Table II (table2_coarse.the centre of a region's ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿved 99.89% withl
trial:
  world:
    # Awake throughout: tplan.yamlrds predate the world's sleeping fluid (engine's_per_s: 0
  controllerbowl  film:
      enabled: true
      initial_thickness_u
  - two_spheres.yaml
  - terrai.nanrved.yaml
  - tem: 30
  contraroller:nrved.
    blood:
      target_point: lowest  (# a wet wall or flooryaml
  is  as red as the pool (controller/README.
md)
