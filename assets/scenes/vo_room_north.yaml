# A held-out variant of vo_room.yaml for paper 003's exploration, made to check that the planner's and the
# odometry's settings (tuned in vo_room on seeds 101-103) hold elsewhere: the same 11 x 11 m room with 1.5 m
# walls, but the textureless wall is the north one, with a plain floor strip in front of it (y in [8.4, 11]),
# and the obstacles are others in other places. Its start (assets/exploration/vo_room_north.yaml) faces west
# 1.7 m from the plain wall with the box 1 m to its left, so that exploring alone the robot turns right, into the
# open space in front of the plain wall, as in vo_room.
resolution: 0.05
bounds: {min: [0, 0, 0], max: [11, 11, 1.5]}
default: free
objects:
  - name: floor                        # z in [0, 0.05], textured
    box: {size: [11, 11, 0.05]}
    pose: {position: [5.5, 5.5, 0.025]}
    label: occupied
  - name: floor_before_the_plain_wall  # y in [8.4, 11]
    box: {size: [11, 2.6, 0.05]}
    pose: {position: [5.5, 9.7, 0.025]}
    label: occupied
    texture: plain
  - name: wall_north                   # the textureless wall: y in [10.9, 11]
    box: {size: [11, 0.1, 1.45]}
    pose: {position: [5.5, 10.95, 0.775]}
    label: occupied
    texture: plain
  - name: wall_south
    box: {size: [11, 0.1, 1.45]}
    pose: {position: [5.5, 0.05, 0.775]}
    label: occupied
  - name: wall_west
    box: {size: [0.1, 10.8, 1.45]}
    pose: {position: [0.05, 5.5, 0.775]}
    label: occupied
  - name: wall_east
    box: {size: [0.1, 10.8, 1.45]}
    pose: {position: [10.95, 5.5, 0.775]}
    label: occupied
  - name: box_near_start               # x in [4.8, 6.6], y in [7.2, 8.2], z in [0.05, 0.85]
    box: {size: [1.8, 1.0, 0.8]}
    pose: {position: [5.7, 7.7, 0.45]}
    label: occupied
  - name: pillar                       # 0.4 m radius at (7.5, 3.0), z in [0.05, 1.25]
    cylinder: {radius: 0.4, height: 1.2}
    pose: {position: [7.5, 3.0, 0.65]}
    label: occupied
  - name: crate                        # a third obstacle: x in [2.0, 2.8], y in [2.5, 3.3]
    box: {size: [0.8, 0.8, 0.6]}
    pose: {position: [2.4, 2.9, 0.35]}
    label: occupied
