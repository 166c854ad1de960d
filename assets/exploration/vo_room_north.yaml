# `vantage explore`'s parameters for assets/scenes/vo_room_north.yaml (the held-out room of paper 003's
# exploration): those of default.yaml, with that room's start. Lengths in metres, angles in degrees only in keys
# ending in _deg. Each key is also a flag (--w-loc, --h-loc, --hp, --predict ...).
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
start: {x: 5.7, y: 9.25, heading_deg: 180}   # vo_room_north's start, see assets/scenes/vo_room_north.yaml
max_steps: 920         # 230 s of driving: the paper's longest run lasted 229 s
