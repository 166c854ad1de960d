# Unknown voxels in view against the yaw of a camera at the search's start (README: Python). Run from the
# repository root: PYTHONPATH=build/python /usr/bin/python3 examples/unknown_by_yaw.py  -> unknown_by_yaw.png
import numpy as np, matplotlib; matplotlib.use("Agg"); import matplotlib.pyplot as plt, vantage
world = vantage.load_world("assets/scenes/search_room_unknown.yaml")
camera = vantage.load_camera("assets/cameras/default.yaml")
evaluator = vantage.make_evaluator("embree", world)
yaw = np.radians(np.arange(0, 360, 5))
poses = np.tile(np.eye(4), (len(yaw), 1, 1))  # world_T_camera; camera z forward, y down
poses[:, :3, 0] = np.stack([np.sin(yaw), -np.cos(yaw), 0 * yaw], 1)   # camera x: the image's right
poses[:, :3, 1] = [0, 0, -1]                                         # camera y: down
poses[:, :3, 2] = np.stack([np.cos(yaw), np.sin(yaw), 0 * yaw], 1)    # camera z: looking along yaw
poses[:, :3, 3] = [1.0, 2.0, 1.3]
counts = evaluator.evaluate(camera, poses)                           # a dict of numpy arrays, one per count
plt.plot(np.degrees(yaw), counts["unknown_voxels"]); plt.xlabel("yaw (deg)"); plt.ylabel("unknown voxels in view")
plt.savefig("unknown_by_yaw.png")
