# The third modelling object: a chair of primitives at 2 cm (four legs 4 x 4 cm under a 44 x 44 x 4 cm seat at
# 0.42-0.46 m, a stretcher between the front legs, two back posts up to 0.90 m and two back slats; every face on a
# multiple of 2 cm, the voxel faces), on the floor
# of the statue's 3.2 x 3.2 x 1.6 m room, its back towards -y. The seat's underside and the legs' inner faces
# under it are hidden from a humanoid's head (0.85 m and up): the observable surface leaves them out.
resolution: 0.02
bounds: {min: [-1.6, -1.6, 0], max: [1.6, 1.6, 1.6]}
default: free
objects:
  - {name: floor, box: {size: [3.2, 3.2, 0.02]}, pose: {position: [0, 0, 0.01]}, label: occupied}
  - {name: leg_front_left, box: {size: [0.04, 0.04, 0.40]}, pose: {position: [-0.18, 0.18, 0.22]}, label: occupied}   # z 0.02-0.42
  - {name: leg_front_right, box: {size: [0.04, 0.04, 0.40]}, pose: {position: [0.18, 0.18, 0.22]}, label: occupied}
  - {name: leg_back_left, box: {size: [0.04, 0.04, 0.40]}, pose: {position: [-0.18, -0.18, 0.22]}, label: occupied}
  - {name: leg_back_right, box: {size: [0.04, 0.04, 0.40]}, pose: {position: [0.18, -0.18, 0.22]}, label: occupied}
  - {name: stretcher, box: {size: [0.32, 0.04, 0.04]}, pose: {position: [0, 0.18, 0.16]}, label: occupied}            # z 0.14-0.18
  - {name: seat, box: {size: [0.44, 0.44, 0.04]}, pose: {position: [0, 0, 0.44]}, label: occupied}                   # z 0.42-0.46
  - {name: post_left, box: {size: [0.04, 0.04, 0.44]}, pose: {position: [-0.18, -0.20, 0.68]}, label: occupied}      # z 0.46-0.90
  - {name: post_right, box: {size: [0.04, 0.04, 0.44]}, pose: {position: [0.18, -0.20, 0.68]}, label: occupied}
  - {name: slat_low, box: {size: [0.32, 0.04, 0.08]}, pose: {position: [0, -0.20, 0.64]}, label: occupied}           # z 0.60-0.68
  - {name: slat_high, box: {size: [0.32, 0.04, 0.08]}, pose: {position: [0, -0.20, 0.84]}, label: occupied}          # z 0.80-0.88
