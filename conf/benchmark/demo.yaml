# make demo: the Table II protocol on 70 of the default set's 420 target areas, spread evenly
# over its 14 held-out objects (5 each); top-10 executed.
defaults:
  - default
  - _self_
num_areas: 70
