# make demo: the Table II protocol on 75 target areas spread evenly over the set
# (benchmark_set=demo: 5 held-out objects x 3 views x 10 areas, 15 per object); top-10 executed.
defaults:
  - default
  - _self_
num_areas: 75
# Evenly over the store's order (15 per object): the built-in set rebuilds area for area.
pick: spread
