# Paper 003's exploration room: 11 x 11 m with 1.5 m walls, the east wall textureless (`texture: plain`, as the
# paper's low-texture wall), the floor textured except a plain strip in front of that wall (with a plain floor
# everywhere, visual odometry had only walls 5-10 m away to track and failed wherever the robot looked), two
# textured obstacles. `vantage explore`'s default start (assets/exploration/
# default.yaml) faces north 1.7 m from the textureless wall with the first obstacle 0.9 m to its left: exploring
# alone, the robot turns right, into the open space in front of the plain wall.
resolution: 0.05
bounds: {min: [0, 0, 0], max: [11, 11, 1.5]}
default: free
objects:
  - name: floor                        # z in [0, 0.05], textured
    box: {size: [11, 11, 0.05]}
    pose: {position: [5.5, 5.5, 0.025]}
    label: occupied
  - name: floor_before_the_plain_wall  # x in [8.4, 11]: the floor in front of the plain wall is plain too
    box: {size: [2.6, 11, 0.05]}
    pose: {position: [9.7, 5.5, 0.025]}
    label: occupied
    texture: plain
  - name: wall_west                    # walls 0.1 m thick, inside the bounds, on the floor
    box: {size: [0.1, 11, 1.45]}
    pose: {position: [0.05, 5.5, 0.775]}
    label: occupied
  - name: wall_east                    # the textureless wall: x in [10.9, 11]
    box: {size: [0.1, 11, 1.45]}
    pose: {position: [10.95, 5.5, 0.775]}
    label: occupied
    texture: plain
  - name: wall_south
    box: {size: [10.8, 0.1, 1.45]}
    pose: {position: [5.5, 0.05, 0.775]}
    label: occupied
  - name: wall_north
    box: {size: [10.8, 0.1, 1.45]}
    pose: {position: [5.5, 10.95, 0.775]}
    label: occupied
  - name: obstacle_near_start          # x in [7.4, 8.4], y in [4.0, 6.0], z in [0.05, 1.05]
    box: {size: [1.0, 2.0, 1.0]}
    pose: {position: [7.9, 5.0, 0.55]}
    label: occupied
  - name: obstacle_far                 # a pillar of 0.5 m radius at (4, 7.5), z in [0.05, 1.05]
    cylinder: {radius: 0.5, height: 1.0}
    pose: {position: [4.0, 7.5, 0.55]}
    label: occupied
