# Acceptance world of issue 6: 6 rows of 40 m at a heading of 30° in map.
name: six_rows_30deg
vineyard:
  rows: 6
  row_length_m: 40.0
  heading_deg: 30.0
