# A soldier-like statue (paper 001's test object), made of primitives at 2 cm: a plinth, two legs with a gap, a
# torso, a hanging left arm with a gap to the torso, a right forearm held forward over a rifle (an overhang with
# a pocket under it), a head and a hat whose brim overhangs. About 0.5 x 0.45 x 1.2 m, centred on (0, 0), on the
# floor of a 3.2 x 3.2 x 1.6 m room that leaves the head space to walk round it. Faces lie on multiples of 2 cm.
resolution: 0.02
bounds: {min: [-1.6, -1.6, 0], max: [1.6, 1.6, 1.6]}
default: free
objects:
  - {name: floor, box: {size: [3.2, 3.2, 0.02]}, pose: {position: [0, 0, 0.01]}, label: occupied}
  - {name: plinth, box: {size: [0.36, 0.32, 0.10]}, pose: {position: [0, 0, 0.07]}, label: occupied}          # z 0.02-0.12
  - {name: left_leg, cylinder: {radius: 0.06, height: 0.44}, pose: {position: [-0.08, 0, 0.34]}, label: occupied}  # z 0.12-0.56
  - {name: right_leg, cylinder: {radius: 0.06, height: 0.44}, pose: {position: [0.08, 0, 0.34]}, label: occupied}
  - {name: torso, box: {size: [0.30, 0.18, 0.36]}, pose: {position: [0, 0, 0.74]}, label: occupied}          # z 0.56-0.92
  - {name: left_shoulder, box: {size: [0.12, 0.10, 0.06]}, pose: {position: [-0.19, 0, 0.89]}, label: occupied}
  - {name: left_arm, cylinder: {radius: 0.04, height: 0.32}, pose: {position: [-0.21, 0, 0.72]}, label: occupied}  # 2 cm from the torso
  - {name: right_upper_arm, box: {size: [0.08, 0.08, 0.14]}, pose: {position: [0.19, 0, 0.85]}, label: occupied}
  - {name: right_forearm, box: {size: [0.08, 0.26, 0.08]}, pose: {position: [0.19, 0.13, 0.78]}, label: occupied}  # forward to y = 0.26
  - {name: rifle, box: {size: [0.04, 0.04, 0.70]}, pose: {position: [0.19, 0.24, 0.62]}, label: occupied}       # z 0.27-0.97
  - {name: neck, cylinder: {radius: 0.04, height: 0.04}, pose: {position: [0, 0, 0.94]}, label: occupied}
  - {name: head, sphere: {radius: 0.09}, pose: {position: [0, 0, 1.02]}, label: occupied}
  - {name: hat_brim, cylinder: {radius: 0.14, height: 0.02}, pose: {position: [0, 0, 1.10]}, label: occupied}  # z 1.09-1.11
  - {name: hat_crown, cylinder: {radius: 0.08, height: 0.10}, pose: {position: [0, 0, 1.16]}, label: occupied}
