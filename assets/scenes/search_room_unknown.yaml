# What a robot knows when it starts searching search_room.yaml: the floor and the walls (a building plan), a
# free region around its start position (1.0, 2.0, 1.3) and nothing else; the obstacles and the target lie
# somewhere in the unknown interior.
resolution: 0.05
bounds: {min: [0, 0, 0], max: [6, 4, 1.5]}
default: unknown
objects:
  - name: floor
    box: {size: [6, 4, 0.05]}
    pose: {position: [3, 2, 0.025]}
    label: occupied
  - name: wall_west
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
  - name: seen_at_start               # x in [0.1, 1.9], y in [1.0, 3.0], z in [0.05, 1.5]
    box: {size: [1.8, 2.0, 1.45]}
    pose: {position: [1.0, 2.0, 0.775]}
    label: free
