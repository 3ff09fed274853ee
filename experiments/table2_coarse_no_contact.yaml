# Table II with coarse fluid (table2_coarse.yaml) and no contact forces: the tube
# passes through the phantom, as every record before contact did. The baseline for
# what contact costs and changes:
#   ctcr-suction run experiments/table2_coarse_no_contact.yaml --out out/table2_coarse_no_contact --jobs 2
include:
  - table2_coarse.yaml
trial:
  world:
    contact:
      enabled: false
