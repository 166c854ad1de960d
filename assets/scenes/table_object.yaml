# A table at 1 cm resolution with three meshes on it: a mug (OBJ, landmark 1), a wedge (PLY) and a pyramid (STL,
# landmark 2, turned by 30°).
resolution: 0.01
bounds: {min: [-0.6, -0.4, 0], max: [0.6, 0.4, 1.0]}
default: free
objects:
  - name: floor                       # z in [0, 0.02]
    box: {size: [1.2, 0.8, 0.02]}
    pose: {position: [0, 0, 0.01]}
    label: occupied
  - name: table_top                   # z in [0.72, 0.76]
    box: {size: [1.0, 0.6, 0.04]}
    pose: {position: [0, 0, 0.74]}
    label: occupied
  - {name: leg_1, box: {size: [0.04, 0.04, 0.70]}, pose: {position: [0.46, 0.26, 0.37]}, label: occupied}
  - {name: leg_2, box: {size: [0.04, 0.04, 0.70]}, pose: {position: [-0.46, 0.26, 0.37]}, label: occupied}
  - {name: leg_3, box: {size: [0.04, 0.04, 0.70]}, pose: {position: [0.46, -0.26, 0.37]}, label: occupied}
  - {name: leg_4, box: {size: [0.04, 0.04, 0.70]}, pose: {position: [-0.46, -0.26, 0.37]}, label: occupied}
  - name: mug                         # base centred at the position, handle towards +x
    mesh: {file: ../meshes/mug.obj}
    pose: {position: [0.1, 0.05, 0.76], rpy_deg: [0, 0, 0]}
    label: landmark
    id: 1
  - name: wedge
    mesh: {file: ../meshes/wedge.ply, scale: 0.5}
    pose: {position: [-0.35, -0.2, 0.76]}
    label: occupied
  - name: pyramid
    mesh: {file: ../meshes/pyramid.stl, scale: 0.5}
    pose: {position: [-0.2, 0.05, 0.76], rpy_deg: [0, 0, 30]}
    label: landmark
    id: 2
