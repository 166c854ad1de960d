# `vantage explore` in vo_room with two of ours on top of assets/exploration/default.yaml's paper settings: J_loc
# also drops the points whose predicted disparity the stereo odometry cannot measure (stereo_range), and the control
# library leaves out the sequences that turn one way, then the other (turn_back_sequences off; with the stereo range
# the robot rocked in place between two of them). bench/results/explore_stereo_range is the Table 1 grid with this
# file: `PARAMETERS=assets/exploration/stereo_range.yaml RESULTS=bench/results/explore_stereo_range
# bash bench/explore_sweep.sh`.
w_loc: 0.05
w_expl: 0.3
w_obs: 0.7
h_loc: 1
t_e: 0.25
hp: 20
hc: 8
v_max: 0.25
omega_max_deg: 22.918311805232928   # 0.4 rad/s
predict: paper
stereo_range: true
turn_back_sequences: false
start: {x: 9.3, y: 5.0, heading_deg: 90}   # vo_room's start, see assets/scenes/vo_room.yaml
max_steps: 920
