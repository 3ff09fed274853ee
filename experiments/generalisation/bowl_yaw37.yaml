# Generalisation (issue 39): bowl turned 37 deg from its placement 0, an angle that no
# plan of the paper's has. Seeds 1 and 2 at the default 0.5 mm (generalisation.yaml).
name: bowl_yaw37
scenario: bowl
placements: [0]
seeds: [1, 2]
trial:
  placement_yaw_deg: 37
