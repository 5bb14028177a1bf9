# A curved vineyard of five rows with denser canopy, missing plants and an obstacle.
name: curved
seed: 7
vineyard:
  rows: 5
  row_length_m: 30.0
  heading_deg: 30.0
  curvature_1pm: 0.02
  canopy_density: 0.8
  missing_plant_prob: 0.05
obstacles:
  - {x_m: 12.0, y_m: 9.5, radius_m: 0.3}
gnss: {noise_std_m: 0.6, canopy_noise_std_m: 0.3}
