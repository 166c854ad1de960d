#!/usr/bin/env python3
"""A robot driver for `vantage search|model --robot-driver` (protocol vantage-robot/1, see the README).

It simulates the robot: every move is reached exactly, and every capture renders the scene from the two camera
poses Vantage sends, with `vantage render` (textured grey images, and the left view's raw labels as a stand-in
for a recogniser). A driver for a real robot answers the same lines by moving it and grabbing its cameras.

usage: simulated_robot_driver.py VANTAGE SCENE CAMERA   (CAMERA: the head's rectified camera file)
"""
import json, os, subprocess, sys, tempfile

vantage, scene, camera = sys.argv[1:4]
work = tempfile.mkdtemp(prefix="vantage_driver_")
for number, line in enumerate(sys.stdin):  # the request's number names its frame's files
    request = json.loads(line)
    if request["op"] == "hello":
        reply = {"ok": True, "head": request["start"]}  # a real robot reports where it stands
    elif request["op"] == "move":
        reached = {"camera": request["camera"]} if "camera" in request else {"head": request["head"]}
        reply = {"ok": True, "reached": reached, "completed": True, "walked": request.get("path_length", 0)}
    elif request["op"] == "capture":
        frame = {"stamp": number, "labels": os.path.join(work, f"{number}_labels.png")}
        for side in ("left", "right"):
            frame[side] = os.path.join(work, f"{number}_{side}.png")
            pose = ",".join(repr(v) for v in request[side + "_camera"])
            labels = ["--labels", frame["labels"]] if side == "left" else []
            subprocess.run([vantage, "render", "--world", scene, "--camera", camera, "--pose", pose, "--out",
                            os.path.join(work, "view.png"), "--grey", frame[side], *labels],
                           check=True, stdout=subprocess.DEVNULL)
        reply = {"ok": True, "frame": frame}
    else:  # bye
        break
    print(json.dumps(reply), flush=True)
