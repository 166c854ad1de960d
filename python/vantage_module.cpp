// The Python module `vantage` (pybind11 + numpy): worlds from files or label arrays, cameras, evaluators that
// score a whole (N, 7) or (N, 4, 4) array of poses in one call (no Python loop per pose, the GIL released while
// the backend works) and return one numpy array per count, and renders as class / id / depth arrays.
#include "engine/assets.h"
#include "engine/camera_io.h"
#include "engine/error.h"
#include "engine/evaluator.h"
#include "engine/pose_io.h"
#include "engine/world.h"
#include "engine/world_io.h"
#include "python/episodes.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace vantage;

namespace {

// Poses from an (N, 7) array of x, y, z, qw, qx, qy, qz (unit quaternions, within the tolerance of pose files)
// or an (N, 4, 4) array of world_T_camera matrices (a rotation in the upper left, 0 0 0 1 below).
std::vector<Pose> poses_from_array(const py::array_t<double, py::array::c_style | py::array::forcecast>& array) {
  const auto shape = array.shape();
  std::vector<Pose> poses;
  const double* data = array.data();
  if (array.ndim() == 2 && shape[1] == 7) {
    poses.reserve(std::size_t(shape[0]));
    for (py::ssize_t i = 0; i < shape[0]; ++i) {
      const double* p = data + 7 * i;
      poses.push_back(pose_from_quaternion({p[0], p[1], p[2]}, p[3], p[4], p[5], p[6], "poses", 0,
                                           "poses[" + std::to_string(i) + "].qw,qx,qy,qz"));
    }
    return poses;
  }
  if (array.ndim() == 3 && shape[1] == 4 && shape[2] == 4) {
    poses.reserve(std::size_t(shape[0]));
    for (py::ssize_t i = 0; i < shape[0]; ++i) {
      const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> m(data + 16 * i);
      const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
      const bool rigid = m.allFinite() && (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
                         r.determinant() > 0 && m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1));
      if (!rigid)
        throw InputError("poses", 0, "poses[" + std::to_string(i) + "]", "a 4x4 matrix that is not rigid",
                         "world_T_camera: a rotation (orthonormal, determinant 1) and a translation, 0 0 0 1 below");
      Pose pose = Pose::Identity();
      pose.linear() = r;
      pose.translation() = m.topRightCorner<3, 1>();
      poses.push_back(pose);
    }
    return poses;
  }
  throw InputError("poses", 0, "shape", std::to_string(array.ndim()) + " dimensions",
                   "an (N, 7) array of x, y, z, qw, qx, qy, qz or an (N, 4, 4) array of world_T_camera");
}

template <typename T>
py::array_t<T> column(const std::vector<ViewCounts>& counts, T (*get)(const ViewCounts&)) {
  py::array_t<T> out(py::ssize_t(counts.size()));
  T* data = out.mutable_data();
  for (std::size_t i = 0; i < counts.size(); ++i) data[i] = get(counts[i]);
  return out;
}

// An evaluator with the world it refers to kept alive. One caller at a time (engine/evaluator.h): with the GIL
// released, two Python threads could otherwise enter the same evaluator.
struct PyEvaluator {
  std::shared_ptr<World> world;
  std::unique_ptr<Evaluator> evaluator;
  std::unique_ptr<std::mutex> busy = std::make_unique<std::mutex>();

  py::dict evaluate(const Camera& camera, const py::array_t<double, py::array::c_style | py::array::forcecast>& poses_array,
                    bool volumetric, std::uint32_t landmark_min_px) {
    const std::vector<Pose> poses = poses_from_array(poses_array);
    EvaluateOptions options;
    options.volumetric = volumetric;
    options.landmark_min_px = landmark_min_px;
    std::vector<ViewCounts> counts;
    {
      py::gil_scoped_release release;
      const std::lock_guard<std::mutex> one_caller(*busy);
      counts = evaluator->evaluate(camera, poses, options);
    }
    py::dict out;
    out["status"] = column<std::uint8_t>(counts, [](const ViewCounts& c) { return std::uint8_t(c.status); });
    out["unknown_px"] = column<std::uint64_t>(counts, [](const ViewCounts& c) { return c.unknown_px; });
    out["occupied_px"] = column<std::uint64_t>(counts, [](const ViewCounts& c) { return c.occupied_px; });
    out["landmark_px"] = column<std::uint64_t>(counts, [](const ViewCounts& c) { return c.landmark_px; });
    out["background_px"] = column<std::uint64_t>(counts, [](const ViewCounts& c) { return c.background_px; });
    out["out_of_range_px"] = column<std::uint64_t>(counts, [](const ViewCounts& c) { return c.out_of_range_px; });
    out["distinct_landmarks"] =
        column<std::uint32_t>(counts, [](const ViewCounts& c) { return c.distinct_landmarks; });
    out["unknown_voxels"] = column<std::uint64_t>(counts, [](const ViewCounts& c) { return c.unknown_voxels; });
    out["weighted_sum"] = column<double>(counts, [](const ViewCounts& c) { return c.weighted_sum; });
    return out;
  }

  // For bench/python_overhead.py: the C++ API's own time for the same batch (poses converted beforehand, no
  // Python objects made), the median of `repeats` calls, in seconds.
  double time_cpp_evaluate(const Camera& camera,
                           const py::array_t<double, py::array::c_style | py::array::forcecast>& poses_array,
                           int repeats) {
    const std::vector<Pose> poses = poses_from_array(poses_array);
    std::vector<double> seconds;
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> one_caller(*busy);
    for (int k = 0; k < std::max(repeats, 1); ++k) {
      const auto start = std::chrono::steady_clock::now();
      const std::vector<ViewCounts> counts = evaluator->evaluate(camera, poses);
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(seconds.begin(), seconds.end());
    return seconds[seconds.size() / 2];
  }

  py::dict render(const Camera& camera, py::array_t<double, py::array::c_style | py::array::forcecast> pose) {
    py::array_t<double, py::array::c_style | py::array::forcecast> one = pose;
    if (pose.ndim() == 1) one = pose.reshape({py::ssize_t(1), pose.shape(0)});
    else if (pose.ndim() == 2 && pose.shape(0) == 4) one = pose.reshape({py::ssize_t(1), py::ssize_t(4), py::ssize_t(4)});
    const std::vector<Pose> poses = poses_from_array(one);
    if (poses.size() != 1)
      throw InputError("pose", 0, "pose", std::to_string(poses.size()) + " poses", "one pose (7 numbers or a 4x4)");
    LabelImage image;
    {
      py::gil_scoped_release release;
      const std::lock_guard<std::mutex> one_caller(*busy);
      image = evaluator->render(camera, poses.front());
    }
    const std::vector<py::ssize_t> shape{image.height, image.width};
    py::array_t<std::uint8_t> classes(shape);
    py::array_t<std::uint16_t> ids(shape);
    py::array_t<float> depth(shape), range(shape);
    for (std::size_t k = 0; k < image.classes.size(); ++k) {
      classes.mutable_data()[k] = std::uint8_t(image.classes[k]);
      ids.mutable_data()[k] = image.landmark_ids[k];
      depth.mutable_data()[k] = image.depths[k];
      range.mutable_data()[k] = image.ranges[k];
    }
    py::dict out;
    out["class"] = classes;
    out["id"] = ids;
    out["depth"] = depth;
    out["range"] = range;
    return out;
  }
};

// A world from an (nx, ny, nz) array of labels (0 free, 1 occupied, 2 unknown, 3 landmark) and, for landmarks,
// an array of ids of the same shape; index [x, y, z] is the voxel whose minimum corner is origin + resolution·(x, y, z).
std::shared_ptr<World> world_from_labels(const py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>& labels,
                                         double resolution, const std::array<double, 3>& origin,
                                         const std::optional<py::array_t<std::uint16_t, py::array::c_style |
                                                                                           py::array::forcecast>>& ids) {
  if (labels.ndim() != 3)
    throw InputError("labels", 0, "shape", std::to_string(labels.ndim()) + " dimensions", "an (nx, ny, nz) array");
  if (ids && (ids->ndim() != 3 || ids->shape(0) != labels.shape(0) || ids->shape(1) != labels.shape(1) ||
              ids->shape(2) != labels.shape(2)))
    throw InputError("ids", 0, "shape", "not the labels' shape", "an array of the labels' shape");
  for (int axis = 0; axis < 3; ++axis)
    if (labels.shape(axis) > (py::ssize_t(1) << 30))
      throw InputError("labels", 0, "shape", std::to_string(labels.shape(axis)) + " voxels along an axis",
                       "at most 2^30 voxels along each axis");
  const Eigen::Vector3i dims(int(labels.shape(0)), int(labels.shape(1)), int(labels.shape(2)));
  auto world = std::make_shared<World>(Eigen::Vector3d(origin[0], origin[1], origin[2]), resolution, dims);
  const auto l = labels.unchecked<3>();
  for (int x = 0; x < dims.x(); ++x)
    for (int y = 0; y < dims.y(); ++y)
      for (int z = 0; z < dims.z(); ++z) {
        const std::uint8_t code = l(x, y, z);
        if (code > 3)
          throw InputError("labels", 0, "labels[" + std::to_string(x) + ", " + std::to_string(y) + ", " +
                                            std::to_string(z) + "]",
                           std::to_string(code), "0 (free), 1 (occupied), 2 (unknown) or 3 (landmark)");
        if (code == 0) continue;
        Cell cell{Label(code), 0};
        if (cell.label == Label::landmark) {
          if (!ids) throw InputError("ids", 0, "ids", "none", "landmark ids, for labels of 3 (landmark)");
          cell.landmark_id = ids->unchecked<3>()(x, y, z);
        }
        world->set({x, y, z}, cell);
      }
  return world;
}

Cell cell_at(const World& world, int x, int y, int z) {
  if (!world.contains({x, y, z}))
    throw py::index_error("voxel (" + std::to_string(x) + ", " + std::to_string(y) + ", " + std::to_string(z) +
                          ") is outside the world's dims");
  return world.at({x, y, z});
}

}  // namespace

PYBIND11_MODULE(vantage, m) {
  m.doc() = "Vantage: score camera views of a labelled 3-D world (pixel and volumetric counts per pose).";
  // Bad input is a ValueError whose text names the file (or argument), field, value and rule.
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<BackendUnavailable>(m, "BackendUnavailable", PyExc_RuntimeError);
  m.attr("STATUS") = py::make_tuple("ok", "inside_occupied", "inside_unknown", "outside_world", "invalid_pose");
  // The codes of render()'s class array (not the world's labels below).
  m.attr("PIXEL_CLASS") = py::make_tuple("background", "unknown", "occupied", "landmark", "out_of_range");
  m.attr("FREE") = 0;
  m.attr("OCCUPIED") = 1;
  m.attr("UNKNOWN") = 2;
  m.attr("LANDMARK") = 3;

  py::class_<World, std::shared_ptr<World>>(m, "World")
      .def_property_readonly("dims", [](const World& w) { return std::array<int, 3>{w.dims().x(), w.dims().y(), w.dims().z()}; })
      .def_property_readonly("resolution", &World::resolution)
      .def_property_readonly("origin", [](const World& w) { return std::array<double, 3>{w.origin().x(), w.origin().y(), w.origin().z()}; })
      .def("label", [](const World& w, int x, int y, int z) { return int(cell_at(w, x, y, z).label); })
      .def("landmark_id", [](const World& w, int x, int y, int z) { return cell_at(w, x, y, z).landmark_id; });
  m.def("asset_path", [](const std::string& relative) { return asset_path(relative).string(); }, py::arg("relative"),
        "A file of the shipped assets, e.g. asset_path('scenes/search_room.yaml')");
  m.def("load_world", [](const std::string& path) { return std::make_shared<World>(load_world(path)); },
        py::arg("path"), "A world from an OctoMap file (.bt, .ot) or a scene (.yaml)");
  m.def("world_from_labels", &world_from_labels, py::arg("labels"), py::arg("resolution"),
        py::arg("origin") = std::array<double, 3>{0, 0, 0}, py::arg("ids") = std::nullopt,
        "A world from an (nx, ny, nz) uint8 array: 0 free, 1 occupied, 2 unknown, 3 landmark (ids: same shape)");

  py::class_<Camera>(m, "Camera")
      .def(py::init([](int width, int height, double fx, double fy, double cx, double cy, double near, double far,
                       double min_range, double max_range, const std::string& distortion_model,
                       const std::vector<double>& distortion) {
             Camera c;
             c.width = width, c.height = height, c.fx = fx, c.fy = fy, c.cx = cx, c.cy = cy;
             c.near = near, c.far = far, c.min_range = min_range, c.max_range = max_range;
             const std::map<std::string, DistortionModel> models = {{"none", DistortionModel::none},
                                                                     {"plumb_bob", DistortionModel::plumb_bob},
                                                                     {"equidistant", DistortionModel::equidistant}};
             const auto model = models.find(distortion_model);
             if (model == models.end())
               throw InputError("Camera", 0, "distortion_model", distortion_model, "none, plumb_bob or equidistant");
             const std::size_t most = distortion_coefficient_count(model->second);
             if (distortion.size() > most)
               throw InputError("Camera", 0, "distortion", std::to_string(distortion.size()) + " coefficients",
                                "at most " + std::to_string(most) + " for " + distortion_model);
             std::array<double, 5> coefficients{};
             std::copy(distortion.begin(), distortion.end(), coefficients.begin());
             if (model->second != DistortionModel::none) c.distortion = Distortion(model->second, coefficients);
             c.validate("Camera");
             return c;
           }),
           py::arg("width"), py::arg("height"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
           py::arg("near") = 0.05, py::arg("far") = 100.0, py::arg("min_range") = 0.0,
           py::arg("max_range") = std::numeric_limits<double>::infinity(), py::arg("distortion_model") = "none",
           py::arg("distortion") = std::vector<double>{},
           "A camera; distortion: plumb_bob k1 k2 p1 p2 [k3] or equidistant k1 k2 k3 k4 of the raw image (the "
           "ray-casting backends reference, embree and egl-compute trace it; egl refuses it). A model given here is a "
           "lens even with all-zero coefficients (a camera file's all-zero coefficients are a pinhole)")
      .def_property_readonly("distortion_model",
                             [](const Camera& c) { return distortion_model_name(c.distortion.model()); })
      .def_property_readonly("distortion", [](const Camera& c) {
        const auto& k = c.distortion.coefficients();
        return std::vector<double>(k.begin(), k.begin() + std::ptrdiff_t(distortion_coefficient_count(c.distortion.model())));
      })
      .def("ray_directions", [](const Camera& c) {
        // (H, W, 3): each pixel's camera-frame ray (x, y, 1), through the lens for a distorted camera.
        py::array_t<double> rays({c.height, c.width, 3});
        auto out = rays.mutable_unchecked<3>();
        for (int j = 0; j < c.height; ++j)
          for (int i = 0; i < c.width; ++i) {
            const Eigen::Vector3d d = c.ray_direction(i, j);
            for (int a = 0; a < 3; ++a) out(j, i, a) = d[a];
          }
        return rays;
      }, "(H, W, 3) array of each pixel's camera-frame ray (x, y, 1)")
      .def_readonly("width", &Camera::width)
      .def_readonly("height", &Camera::height)
      .def_readonly("fx", &Camera::fx)
      .def_readonly("fy", &Camera::fy)
      .def_readonly("cx", &Camera::cx)
      .def_readonly("cy", &Camera::cy);
  m.def("load_camera", &load_camera, py::arg("path"), "A camera from a ROS camera_info YAML file");

  py::class_<PyEvaluator>(m, "Evaluator")
      .def_property_readonly("name", [](const PyEvaluator& e) { return e.evaluator->name(); })
      .def_property_readonly("description", [](const PyEvaluator& e) { return e.evaluator->description(); })
      .def("evaluate", &PyEvaluator::evaluate, py::arg("camera"), py::arg("poses"), py::arg("volumetric") = true,
           py::arg("landmark_min_px") = 1,
           "Counts per pose of an (N, 7) x,y,z,qw,qx,qy,qz or (N, 4, 4) world_T_camera array: a dict of arrays")
      .def("_time_cpp_evaluate", &PyEvaluator::time_cpp_evaluate, py::arg("camera"), py::arg("poses"),
           py::arg("repeats") = 5, "Median seconds of the C++ API's evaluate on the same poses (for benchmarks)")
      .def("render", &PyEvaluator::render, py::arg("camera"), py::arg("pose"),
           "One view: a dict of (H, W) arrays class (uint8, codes of PIXEL_CLASS), id (uint16), depth and range "
           "(float32, inf = none)");
  m.def(
      "make_evaluator",
      [](const std::string& name, std::shared_ptr<World> world, int threads) {
        BackendOptions options;
        options.threads = threads;
        return PyEvaluator{world, make_evaluator(name, *world, options)};
      },
      py::arg("name"), py::arg("world"), py::arg("threads") = 0,
      "An evaluator: reference, embree, egl or egl-compute (threads 0 = every core)");
  m.def("backend_names", &backend_names);
  m.def("backends_for_distorted_cameras", &backends_for_distorted_cameras);
  vantage::python::add_episodes(m);
}
