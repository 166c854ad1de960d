# Localisation-aware MPC exploration (paper 003, Roggeman et al., IFAC 2017), parameters of `vantage explore`
# (planners/mpc_exploration). Lengths in metres, angles in degrees only in keys ending in _deg. Every key is
# optional (the values below are the built-in defaults); unknown keys are errors. Each is also a flag:
# --w-loc, --h-loc, --hp, --predict ...
w_loc: 0.05            # eq. 15; the paper varies it (Table 1); 0 = exploration without the localisation cost
w_expl: 0.3
w_obs: 0.7
h_loc: 1               # J_loc predicted H_loc steps ahead (eq. 16)
t_e: 0.25              # s
hp: 20                 # prediction horizon H_p
hc: 8                  # control horizon H_c
v_max: 0.25            # m/s
omega_max_deg: 22.918311805232928   # 0.4 rad/s
predict: paper         # paper | occlusion
start: {x: 9.3, y: 5.0, heading_deg: 90}   # vo_room's start, see assets/scenes/vo_room.yaml
max_steps: 920         # 230 s of driving: the paper's longest run lasted 229 s
