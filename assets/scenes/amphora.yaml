# The second modelling object: an amphora (../meshes/amphora.obj, read through assimp: a lathed body 0.83 m high
# with a belly of radius 0.23 m, a narrow neck and a flared lip, and two ring handles standing clear of the neck)
# on a 0.48 x 0.48 x 0.2 m plinth, on the floor of the statue's 3.2 x 3.2 x 1.6 m room at 2 cm.
resolution: 0.02
bounds: {min: [-1.6, -1.6, 0], max: [1.6, 1.6, 1.6]}
default: free
objects:
  - {name: floor, box: {size: [3.2, 3.2, 0.02]}, pose: {position: [0, 0, 0.01]}, label: occupied}
  - {name: plinth, box: {size: [0.48, 0.48, 0.20]}, pose: {position: [0, 0, 0.12]}, label: occupied}   # z 0.02-0.22
  - {name: amphora, mesh: {file: ../meshes/amphora.obj}, pose: {position: [0, 0, 0.22]}, label: occupied}  # z 0.22-1.05
