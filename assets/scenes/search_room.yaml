# Object search room (paper 000): a 6 × 4 m room with 1.5 m walls, a large obstacle and a small pillar.
# The target (landmark 1) sits on the floor just behind the large obstacle, so it is hidden from the open,
# western half of the room (x < 3, where a robot starts) and visible from the far side and from the flanks.
resolution: 0.05
bounds: {min: [0, 0, 0], max: [6, 4, 1.5]}
default: free
objects:
  - name: floor                       # z in [0, 0.05]
    box: {size: [6, 4, 0.05]}
    pose: {position: [3, 2, 0.025]}
    label: occupied
  - name: wall_west                   # walls are 0.1 m thick, inside the bounds, on the floor
    box: {size: [0.1, 4, 1.45]}
    pose: {position: [0.05, 2, 0.775]}
    label: occupied
  - name: wall_east
    box: {size: [0.1, 4, 1.45]}
    pose: {position: [5.95, 2, 0.775]}
    label: occupied
  - name: wall_south
    box: {size: [6, 0.1, 1.45]}
    pose: {position: [3, 0.05, 0.775]}
    label: occupied
  - name: wall_north
    box: {size: [6, 0.1, 1.45]}
    pose: {position: [3, 3.95, 0.775]}
    label: occupied
  - name: large_obstacle              # x in [3.8, 4.2], y in [1.25, 2.75], z in [0.05, 1.25]
    box: {size: [0.4, 1.5, 1.2]}
    pose: {position: [4.0, 2.0, 0.65]}
    label: occupied
  - name: small_obstacle              # a pillar, z in [0.05, 0.85]
    cylinder: {radius: 0.25, height: 0.8}
    pose: {position: [2.2, 1.0, 0.45]}
    label: occupied
  - name: target                      # x in [4.55, 4.70], y in [1.95, 2.10], z in [0.05, 0.20]
    box: {size: [0.15, 0.15, 0.15]}
    pose: {position: [4.625, 2.025, 0.125]}
    label: landmark
    id: 1
