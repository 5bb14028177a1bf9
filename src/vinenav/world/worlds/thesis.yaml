# The thesis world (§4.2.2, Fig. 4.2): every key at its default. Copy and edit.
name: thesis
seed: 0                        # layout randomness (jitter, gaps, canopy)
origin: {latitude: 45.0628, longitude: 7.6616, altitude: 240.0}  # map (0,0) in WGS84
vineyard:
  rows: 3                      # corridors to cover; walls = rows + 1
  extra_walls: 2               # further walls on each side (seen through gaps)
  row_length_m: 20.0
  row_spacing_m: 2.8           # wall centre to wall centre
  heading_deg: 0.0             # row direction in map (ENU), CCW from east
  plant_spacing_m: 1.0
  trunk_radius_m: 0.05
  canopy_thickness_m: 0.5
  canopy_density: 0.6          # 0 bare trunks ... 1 solid wall
  post_spacing_m: 5.0
  missing_plant_prob: 0.0      # chance that a plant (trunk and canopy) is absent
  curvature_1pm: 0.0           # signed constant curvature of the rows
  lateral_jitter_m: 0.03
  headland_m: 5.0
obstacles: []                  # [{x_m: .., y_m: .., radius_m: ..}] in map frame
start: {row: 1, lateral_offset_m: 0.0, yaw_offset_deg: 0.0, distance_into_row_m: 0.5}
gnss: {noise_std_m: 0.02, rate_hz: 5.0, canopy_noise_std_m: 0.0}
lidar: {rate_hz: 10.0, noise_std_m: 0.01}
