# Next-best-view object modelling (paper 001, "Treasure hunting for humanoid robot"), parameters of
# `vantage model` (planners/nbv_modelling). Lengths in metres, angles in degrees only in keys ending in _deg.
# Every key is optional (the values below are the built-in defaults); unknown keys are errors.

# The paper's occupancy grid og: the box round the object that starts unknown (the rest of the room is known).
# Its centre is og_center of eq. (2) and the point every start looks at.
grid: {min: [-0.34, -0.34, 0.02], max: [0.34, 0.34, 1.28]}
start: {position: [1.2, 0.0, 1.3]}   # the first view, looking at the grid centre

objective:                 # f_e = λz K_Cz + λx K_Θx + λy K_Θy + λd K_d + λl K_l − λn N_up   (eq. 10, minimised)
  lambda_z: 0.05
  lambda_x: 0.05
  lambda_y: 0.05
  lambda_d: 0.05
  lambda_l: 0.05
  lambda_n: 1.0            # N_up is the fraction of the rating image showing unknown voxels (unknown px / px)
  # Interval constraints (1), (3), (4), each penalised by K_v = (α v − μ)^p (eq. 6) with α = 2/(max − min) and
  # μ = (max + min)/(max − min), so α v − μ runs over [−1, 1] inside the interval.
  camera_z_min: 0.9        # C_zmin (m): a little above the squatting height, so optima stay feasible
  camera_z_max: 1.4        # C_zmax (m): the walking camera height of robots/hrp2.yaml
  tilt_min_deg: -25        # Θ_x = tilt (positive looks down), inside the neck's [-30, 45]
  tilt_max_deg: 40
  roll_min_deg: -8         # Θ_y = roll about the optical axis (HRP-2 leans its body for it)
  roll_max_deg: 8
  p: 16                    # even; large: K_v ≈ 0 inside, steep outside (0.9^16 = 0.19, 1.1^16 = 4.6)
  d_min: 0.8               # eq. (2): minimum distance camera – grid centre (m), for stereo to see the object
  gamma: 10                # eq. (7), 1/m
  r: 1                     # eq. (7)
  # Eq. (7) K_d = exp^r(γ (d_min − d)) is ambiguous in the paper's text: power_of_exp = (exp(γ (d_min − d)))^r
  # (the usual reading of f^r, as sin² x), exp_of_power = exp((γ (d_min − d))^r) with r an odd integer.
  distance_form: power_of_exp
  n_l_min: 3               # eq. (5): landmarks to keep in view
  beta: 0.02               # eq. (8): K_l = β (N_lmin − N_l) when N_l ≥ N_lmin (slight reward for more)
  delta: 1.0               # eq. (9): K_l = exp(δ (N_lmin − N_l)) + δ d(C, C_p) otherwise
  landmark_min_px: 2       # a landmark is visible with at least this many pixels of its id (80 x 60 image)
  invalid_pose_penalty: 10 # ours: added for a pose the engine cannot score (outside the room, in a solid voxel)

newuoa:
  rho_beg: 0.1             # initial trust-region radius (m and rad share it: 10 cm or 5.7°)
  rho_end: 0.005           # final radius, the optimum's accuracy
  max_evaluations: 300     # per NEWUOA run
  restart_cap: 3           # NEWUOA runs per start (restarts from the optimum while it improves)
  # The paper's "fixed sampling of 3D positions centred on the computed one": offsets (radial, tangential,
  # vertical) from the computed start (the previous camera turned 90° about the grid's vertical axis).
  start_offsets: [[0, 0.4, 0], [0, -0.4, 0], [0.25, 0, 0], [-0.15, 0, 0], [0, 0, 0.2], [0, 0, -0.25], [0, 0.8, 0]]
  # Ours: one more start at the view of a dense feasible sample that sees the most of the unknown surface still
  # visible (small patches left late are out of reach of the starts round the computed one).
  start_at_unknown: true
  concurrent: true         # starts in parallel threads, their evaluations batched into one engine call per round

feasibility:               # the simplified posture check (planners/nbv_modelling/feasibility.h)
  squat_camera_z: 0.85     # lowest camera height reachable by squatting (m)
  roll_limit_deg: 10
  object_clearance: 0.1    # footprint (body radius + this) off the grid box (m)

landmarks: {per_view: 8}   # known surface voxels drawn as new landmarks after each view
# log_odds: OctoMap's sensor model (hit 0.7, miss 0.4, clamped), a stray stereo point cleared by later rays
# through it; hard: space carving's rule (a hit is occupied for good, a miss frees only unknown voxels).
map: {sensor_model: log_odds}
stop:
  # Modelled once the unknown surface that some feasible head pose could still see (not hidden behind occupied
  # voxels of the map) is at most this fraction of the unknown surface at the start. Chosen on statue seeds 11-15:
  # at 0.03 one of 5 runs, at 0.02 three of 5, at 0.01 all 5 had 95 % of the true surface a head can see.
  unknown_fraction: 0.01
  min_change_voxels: 10    # a view that makes fewer unknown voxels known ends the run ("does not change")
  max_views: 30
rating_camera: {width: 80, height: 60}   # the head's field of view at a small size, for f_e
# Baseline: views on fixed rings round the grid centre, taken ring by ring, 45° apart on a ring, each ring turned
# against the one before (no view repeats); it ends when every ring view is taken. A ring is [radius, camera
# height, the height on the grid's vertical axis its views look at] (m): the head's 25° vertical field of view
# covers about 0.5 m of the statue at 1.1 m, so the rings look at its top, bottom and middle, then from farther.
circle:
  rings: [[1.1, 1.4, 1.0], [1.1, 1.0, 0.3], [1.1, 1.2, 0.65], [1.4, 1.4, 0.65]]
  step_deg: 45
random: {max_distance: 1.4}                          # baseline: random feasible views, d_min .. this from the centre
landscape: {cells: 32, camera_z: 1.2, tilt_offsets_deg: [-10, 0, 10]}   # Fig. 1 heat map after the first view
stereo_stride: 2           # every 2nd pixel of the 320 x 240 head images becomes a stereo ray
