"""The Python module against the command (the same counts, from the same files) and against geometry worked out
by hand (a world made from a numpy label array). Run by ctest (python_module) with PYTHONPATH at build/python."""
import csv
import io
import json
import os
import subprocess

import numpy as np
import pytest

import vantage

SOURCE = os.environ.get("VANTAGE_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("VANTAGE_CLI", os.path.join(SOURCE, "build", "vantage"))
ROOM = os.path.join(SOURCE, "assets", "scenes", "search_room.yaml")
CAMERA = os.path.join(SOURCE, "assets", "cameras", "default.yaml")
POSES = os.path.join(SOURCE, "assets", "poses", "search_room_poses.csv")
COUNTS = ["unknown_px", "occupied_px", "landmark_px", "background_px", "out_of_range_px", "distinct_landmarks",
          "unknown_voxels"]


def pose_array():
    rows = list(csv.DictReader(open(POSES)))
    return np.array([[float(r[k]) for k in ("x", "y", "z", "qw", "qx", "qy", "qz")] for r in rows])


def matrices(poses):
    """world_T_camera 4x4 matrices of x, y, z, qw, qx, qy, qz rows, by the textbook formula."""
    out = np.zeros((len(poses), 4, 4))
    for k, (x, y, z, w, a, b, c) in enumerate(poses):
        n = np.sqrt(w * w + a * a + b * b + c * c)
        w, a, b, c = w / n, a / n, b / n, c / n
        out[k, :3, :3] = [[1 - 2 * (b * b + c * c), 2 * (a * b - c * w), 2 * (a * c + b * w)],
                          [2 * (a * b + c * w), 1 - 2 * (a * a + c * c), 2 * (b * c - a * w)],
                          [2 * (a * c - b * w), 2 * (b * c + a * w), 1 - 2 * (a * a + b * b)]]
        out[k, :3, 3] = [x, y, z]
        out[k, 3, 3] = 1
    return out


@pytest.mark.parametrize("backend", ["reference", "embree"])
def test_counts_equal_the_commands_for_the_same_files(backend):
    world = vantage.load_world(ROOM)
    camera = vantage.load_camera(CAMERA)
    counts = vantage.make_evaluator(backend, world).evaluate(camera, pose_array())
    text = subprocess.run([CLI, "score", "--world", ROOM, "--camera", CAMERA, "--poses", POSES, "--backend", backend],
                          check=True, capture_output=True, text=True).stdout
    rows = list(csv.DictReader(io.StringIO(text)))
    assert len(rows) == len(counts["status"])
    for k, row in enumerate(rows):
        assert vantage.STATUS[counts["status"][k]] == row["status"]
        for name in COUNTS:
            assert counts[name][k] == int(row[name]), (k, name)
        assert counts["weighted_sum"][k] == pytest.approx(float(row["weighted_sum"]), rel=1e-12)


def test_matrices_give_the_counts_of_their_quaternions():
    world = vantage.load_world(ROOM)
    camera = vantage.load_camera(CAMERA)
    evaluator = vantage.make_evaluator("embree", world)
    by_quaternion = evaluator.evaluate(camera, pose_array())
    by_matrix = evaluator.evaluate(camera, matrices(pose_array()))
    for name in ["status"] + COUNTS:
        np.testing.assert_array_equal(by_quaternion[name], by_matrix[name])


def wall_world():
    """2 x 2 x 2 m at 10 cm, free, a wall at x in [1.5, 1.6] over all of y and z, with a 3 x 3 voxel landmark
    (id 7, y and z in [0.9, 1.2]) in the wall."""
    labels = np.zeros((20, 20, 20), dtype=np.uint8)
    ids = np.zeros(labels.shape, dtype=np.uint16)
    labels[15, :, :] = vantage.OCCUPIED
    labels[15, 9:12, 9:12] = vantage.LANDMARK
    ids[15, 9:12, 9:12] = 7
    return vantage.world_from_labels(labels, 0.1, (0.0, 0.0, 0.0), ids)


# Camera at (0.55, 1.05, 1.05) looking along world +x: camera x = world -y, camera y = world -z.
LOOK_ALONG_X = np.array([[0, 0, 1, 0.55], [-1, 0, 0, 1.05], [0, -1, 0, 1.05], [0, 0, 0, 1]], dtype=float)


@pytest.mark.parametrize("backend", ["reference", "embree"])
def test_a_world_from_labels_counts_what_the_geometry_says(backend):
    # 20 x 20 pixels, f = 10, principal point at the centre: pixel i's ray meets the wall face (x = 1.5, 0.95 m
    # ahead) at y = 1.05 - 0.095 (i - 9.5), inside [0, 2] for every i, so every pixel sees the wall; the landmark
    # face (y, z in [0.9, 1.2]) holds the rays with |i - 9.5| < 1.58, i.e. i in 8..11, and the same for j: 16 pixels.
    world = wall_world()
    assert world.dims == [20, 20, 20] and world.label(15, 10, 10) == vantage.LANDMARK
    camera = vantage.Camera(20, 20, 10, 10, 9.5, 9.5)
    evaluator = vantage.make_evaluator(backend, world)
    counts = evaluator.evaluate(camera, LOOK_ALONG_X[None])
    assert vantage.STATUS[counts["status"][0]] == "ok"
    assert counts["landmark_px"][0] == 16
    assert counts["occupied_px"][0] == 400 - 16
    assert counts["background_px"][0] == 0 and counts["unknown_px"][0] == 0
    assert counts["distinct_landmarks"][0] == 1 and counts["unknown_voxels"][0] == 0
    image = evaluator.render(camera, LOOK_ALONG_X)
    assert image["class"].shape == (20, 20)
    landmark = image["class"] == vantage.PIXEL_CLASS.index("landmark")
    assert (image["class"][~landmark] == vantage.PIXEL_CLASS.index("occupied")).all()
    assert landmark.sum() == 16 and landmark[8:12, 8:12].all()
    assert (image["id"][landmark] == 7).all() and (image["id"][~landmark] == 0).all()
    np.testing.assert_allclose(image["depth"], 0.95, atol=1e-5)


def test_bad_input_is_a_value_error_that_names_it():
    world = wall_world()
    camera = vantage.Camera(20, 20, 10, 10, 9.5, 9.5)
    evaluator = vantage.make_evaluator("reference", world)
    with pytest.raises(ValueError, match="shape"):
        evaluator.evaluate(camera, np.zeros((3, 6)))
    with pytest.raises(ValueError, match=r"poses\[0\]\.qw,qx,qy,qz"):
        evaluator.evaluate(camera, np.array([[1.0, 1.0, 1.0, 2.0, 0.0, 0.0, 0.0]]))
    skewed = LOOK_ALONG_X.copy()
    skewed[0, 1] = 0.5
    with pytest.raises(ValueError, match="not rigid"):
        evaluator.evaluate(camera, skewed[None])
    with pytest.raises(ValueError, match="labels"):
        vantage.world_from_labels(np.full((2, 2, 2), 5, dtype=np.uint8), 0.1)
    with pytest.raises(ValueError, match="backend"):
        vantage.make_evaluator("nonsense", world)
    with pytest.raises(ValueError, match="fx"):
        vantage.Camera(20, 20, -1, 10, 9.5, 9.5)
    with pytest.raises(IndexError):
        world.label(20, 0, 0)
    with pytest.raises(IndexError):
        world.landmark_id(0, -1, 0)


HRP2 = os.path.join(SOURCE, "robots", "hrp2.yaml")


def test_a_search_episode_gives_the_commands_outcome_and_verdict(tmp_path):
    """The same episode (scene, robot, seed, views) through the module and through `vantage search`."""
    result = vantage.run_episode("search", ROOM, HRP2, {"max_views": 3, "seed": 2})
    subprocess.run([CLI, "search", "--scene", ROOM, "--robot", HRP2, "--out", str(tmp_path), "--max-views", "3",
                    "--seed", "2"], check=True, capture_output=True)
    record = json.load(open(tmp_path / "run.json"))
    assert result["end"] == record["outcome"]["end"]
    assert result["truth"] == record["outcome"]["truth"]
    for key, value in result["outcome"].items():
        assert record["outcome"][key] == value, key
    assert result["parameters"]["max_views"] == 3 and result["parameters"]["seed"] == 2
    assert [step["view"] for step in result["steps"]] == [1, 2, 3]
    # The base starts where the first view was taken and stops once per plan (a walk the safety stop cut short
    # is planned again from where it stopped).
    assert result["trajectory"].shape == (1 + sum(step["plans"] for step in result["steps"]), 2)
    assert tuple(result["trajectory"][0]) == (result["steps"][0]["x"], result["steps"][0]["y"])


def test_an_exploration_episode_returns_its_rows_beside_the_truth():
    scene = os.path.join(SOURCE, "assets", "scenes", "vo_room.yaml")
    rover = os.path.join(SOURCE, "robots", "rover.yaml")
    result = vantage.run_episode("explore", scene, rover, {"max_steps": 6, "seed": 1})
    assert result["planner"] == "mpc_exploration"
    assert len(result["rows"]) >= 6
    coverage = [row["coverage"] for row in result["rows"]]
    assert coverage == sorted(coverage)  # explored space only grows
    assert all(0 <= row["true_coverage"] <= 1 for row in result["rows"])


def test_episode_parameters_are_checked_by_name():
    with pytest.raises(vantage.InputError, match="max_veiws"):
        vantage.run_episode("search", ROOM, HRP2, {"max_veiws": 3})
    with pytest.raises(vantage.InputError, match="max_views"):
        vantage.run_episode("search", ROOM, HRP2, {"max_views": -1})
    with pytest.raises(vantage.InputError, match="explore"):
        vantage.run_episode("classify", ROOM, HRP2)


def test_a_search_in_a_generated_room_is_the_commands(tmp_path):
    """generated:SEED names the same room in the module as in `vantage search`."""
    result = vantage.run_episode("search", "generated:5", HRP2, {"max_views": 2, "seed": 3})
    subprocess.run([CLI, "search", "--scene", "generated:5", "--robot", HRP2, "--out", str(tmp_path), "--max-views",
                    "2", "--seed", "3"], check=True, capture_output=True)
    record = json.load(open(tmp_path / "run.json"))
    assert result["truth"] == record["outcome"]["truth"]
    assert result["outcome"]["target_mass"] == record["outcome"]["target_mass"]
    with pytest.raises(vantage.InputError, match="generated:five"):
        vantage.run_episode("search", "generated:five", HRP2)


def test_a_distorted_camera_scores_the_same_on_the_cpu_ray_casters_and_the_raster_backend_refuses_it():
    camera = vantage.load_camera(os.path.join(SOURCE, "assets", "cameras", "wide_plumb_bob_ros2.yaml"))
    assert camera.distortion_model == "plumb_bob"
    assert camera.distortion == [-0.3, 0.1, 0.002, -0.001, 0.0]
    rays = camera.ray_directions()
    assert rays.shape == (240, 320, 3) and np.all(rays[..., 2] == 1)
    # Barrel distortion: the corner pixel's ray is further out than the pinhole's through the same pixel.
    assert abs(rays[0, 0, 0]) > abs((0 - camera.cx) / camera.fx)
    world = vantage.load_world(ROOM)
    poses = pose_array()
    reference = vantage.make_evaluator("reference", world).evaluate(camera, poses)
    embree = vantage.make_evaluator("embree", world).evaluate(camera, poses)
    for key in COUNTS:
        assert np.array_equal(reference[key], embree[key]), key
    assert sorted(vantage.backends_for_distorted_cameras()) == ["egl-compute", "embree", "reference"]
    try:
        gl = vantage.make_evaluator("egl", world)
    except vantage.BackendUnavailable:
        return
    with pytest.raises(vantage.InputError, match="distortion_model"):
        gl.evaluate(camera, poses)


def test_a_modelling_episode_gives_the_commands_outcome_and_verdict(tmp_path):
    statue = os.path.join(SOURCE, "assets", "scenes", "statue.yaml")
    result = vantage.run_episode("model", statue, HRP2, {"stop.max_views": 2, "seed": 1})
    subprocess.run([CLI, "model", "--scene", statue, "--robot", HRP2, "--out", str(tmp_path), "--stop.max-views", "2",
                    "--seed", "1"], check=True, capture_output=True)
    record = json.load(open(tmp_path / "run.json"))
    assert result["planner"] == "nbv_modelling"
    assert result["truth"] == record["outcome"]["truth"]
    for key, value in result["outcome"].items():
        assert record["outcome"][key] == value, key
    assert len(result["steps"]) == 2
