# One row of 8 m: a whole mission in ~17 s of sim time (the live view's tests).
name: tiny
vineyard:
  rows: 1
  row_length_m: 8.0
