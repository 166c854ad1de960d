# A 10 m corridor, 2 m wide and 2.5 m high (floor, ceiling, walls 0.1 m thick), with a 1 m wide door in its
# north wall that opens onto an unexplored (unknown) room, and 12 landmarks scattered over the walls' inner faces.
resolution: 0.05
bounds: {min: [0, 0, 0], max: [10, 3.5, 2.5]}
default: free
objects:
  - name: floor
    box: {size: [10, 2, 0.05]}
    pose: {position: [5, 1, 0.025]}
    label: occupied
  - name: ceiling
    box: {size: [10, 2, 0.05]}
    pose: {position: [5, 1, 2.475]}
    label: occupied
  - name: wall_south
    box: {size: [10, 0.1, 2.5]}
    pose: {position: [5, 0.05, 1.25]}
    label: occupied
  - name: wall_north
    box: {size: [10, 0.1, 2.5]}
    pose: {position: [5, 1.95, 1.25]}
    label: occupied
  - name: wall_west
    box: {size: [0.1, 2, 2.5]}
    pose: {position: [0.05, 1, 1.25]}
    label: occupied
  - name: wall_east
    box: {size: [0.1, 2, 2.5]}
    pose: {position: [9.95, 1, 1.25]}
    label: occupied
  - name: door                        # cut through the north wall: x in [4.5, 5.5], z in [0.05, 2.1]
    box: {size: [1.0, 0.1, 2.05]}
    pose: {position: [5, 1.95, 1.075]}
    label: free
unknown_regions:
  - {min: [0, 2.0, 0], max: [10, 3.5, 2.5]}   # the room beyond the door
landmarks:
  # Exposed wall voxels only: the region leaves out the floor and the ceiling.
  random: {count: 12, seed: 7, first_id: 1, within: {min: [0, 0, 0.3], max: [10, 2, 2.2]}}
