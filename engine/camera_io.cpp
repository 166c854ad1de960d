#include "engine/camera_io.h"

#include "engine/error.h"
#include "engine/yaml_fields.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vantage {

namespace {

const std::string kImageSide = "an image side of 1 to 16384 pixels";

// The keys of a camera_info block; a stereo file's left and right blocks take the same keys but `vantage`,
// which belongs to the rendered camera and so stands at the top of a stereo file.
const std::vector<std::string_view> kCameraInfoKeys = {
    "image_width",  "image_height", "camera_name", "camera_matrix", "distortion_model", "distortion_coefficients",
    "rectification_matrix", "projection_matrix"};

// The keys of a ROS 2 sensor_msgs/msg/CameraInfo as `ros2 topic echo` prints it (lower-case k, d, r, p).
const std::vector<std::string_view> kRos2CameraInfoKeys = {"header", "height", "width", "distortion_model", "d",
                                                          "k", "r", "p", "binning_x", "binning_y", "roi"};

// A matrix block {rows, cols, data}: its values and, for errors about one of them, its elements.
struct MatrixBlock {
  std::vector<double> values;
  std::vector<YamlValue> elements;
};

// rows × cols must match the data length; expected_rows/cols = 0 accepts any shape (distortion has 4, 5, 8,
// 12 or 14 coefficients depending on the model).
MatrixBlock read_matrix(const YamlValue& value, int expected_rows, int expected_cols) {
  const YamlMap matrix = value.mapping({"rows", "cols", "data"});
  const YamlValue rows_value = matrix.required("rows"), cols_value = matrix.required("cols");
  const YamlValue data = matrix.required("data");
  const long long rows = rows_value.integer(0, 1'000'000, "a whole number of rows >= 0");
  const long long cols = cols_value.integer(0, 1'000'000, "a whole number of columns >= 0");
  if (expected_rows > 0 && rows != expected_rows) rows_value.fail(std::to_string(expected_rows));
  if (expected_cols > 0 && cols != expected_cols) cols_value.fail(std::to_string(expected_cols));
  MatrixBlock block;
  block.elements = data.list("a list of numbers");
  const std::size_t count = std::size_t(rows) * std::size_t(cols);
  if (block.elements.size() != count)
    data.fail(std::to_string(block.elements.size()) + " elements",
              std::to_string(count) + " elements (rows " + std::to_string(rows) + " x cols " + std::to_string(cols) +
                  ")");
  for (const YamlValue& element : block.elements) block.values.push_back(element.number());
  return block;
}

// A ROS 2 matrix: a flat list of `count` numbers (count = 0: any length).
MatrixBlock read_flat_matrix(const YamlValue& value, std::size_t count) {
  MatrixBlock block;
  block.elements = value.list("a list of numbers");
  if (count > 0 && block.elements.size() != count)
    value.fail(std::to_string(block.elements.size()) + " elements", std::to_string(count) + " elements");
  for (const YamlValue& element : block.elements) block.values.push_back(element.number());
  return block;
}

bool all_zero(const MatrixBlock& block) {
  return std::all_of(block.values.begin(), block.values.end(), [](double value) { return value == 0.0; });
}

template <std::size_t N>
std::array<double, N> as_array(const MatrixBlock& block) {
  std::array<double, N> values{};
  std::copy_n(block.values.begin(), N, values.begin());
  return values;
}

// The element at `index` must be `expected`; `why` completes the error.
void require_element(const MatrixBlock& block, std::size_t index, double expected, const std::string& why) {
  if (block.values[index] != expected) block.elements[index].fail(quote_number(expected) + " (" + why + ")");
}

// One camera_info block, read and checked on its own, with the nodes that later errors about it must name.
struct CameraInfoBlock {
  CameraInfoRecord record;
  YamlValue width, height;
  MatrixBlock camera_matrix;
  std::optional<MatrixBlock> distortion, rectification, projection;
  std::optional<YamlValue> distortion_model, distortion_list;
};

// The checks and the record of a camera_info block once its matrices are read, whichever layout they came in.
void check_and_record(CameraInfoBlock& block) {
  // The domain (1 to 16384 pixels a side) is Camera::validate's to rule on; this only makes sure the value is a
  // whole number that survives the conversion to int.
  block.record.width = int(block.width.integer(-1'000'000'000, 1'000'000'000, kImageSide));
  block.record.height = int(block.height.integer(-1'000'000'000, 1'000'000'000, kImageSide));
  // The renderer's ray model is ((i − cx)/fx, (j − cy)/fy, 1): anything else in K would be ignored.
  const std::string pinhole = "Vantage renders pinholes without skew: K = [fx 0 cx; 0 fy cy; 0 0 1]";
  for (const auto& [index, expected] : std::map<std::size_t, double>{{1, 0.0}, {3, 0.0}, {6, 0.0}, {7, 0.0}, {8, 1.0}})
    require_element(block.camera_matrix, index, expected, pinhole);
  block.record.camera_matrix = as_array<9>(block.camera_matrix);
  if (block.distortion) block.record.distortion_coefficients = block.distortion->values;
  if (block.rectification) block.record.rectification_matrix = as_array<9>(*block.rectification);
  if (block.projection) {
    // [fx' 0 cx' Tx; 0 fy' cy' Ty; 0 0 1 0]: the same ray model, seen from wherever the camera's pose puts it.
    const std::string rectified = "Vantage renders pinholes without skew: P = [fx 0 cx Tx; 0 fy cy Ty; 0 0 1 0]";
    for (const auto& [index, expected] :
         std::map<std::size_t, double>{{1, 0.0}, {4, 0.0}, {8, 0.0}, {9, 0.0}, {10, 1.0}, {11, 0.0}})
      require_element(*block.projection, index, expected, rectified);
    block.record.projection_matrix = as_array<12>(*block.projection);
  }
}

// ROS 1's layout (camera_calibration_parsers, and ROS 2's file writer): image_width, camera_matrix, ...
CameraInfoBlock read_camera_info(const YamlMap& root) {
  CameraInfoBlock block{{}, root.required("image_width"), root.required("image_height"), {}, {}, {}, {}, {}, {}};
  if (const auto name = root.optional("camera_name")) block.record.camera_name = name->string();
  block.camera_matrix = read_matrix(root.required("camera_matrix"), 3, 3);
  block.distortion_model = root.optional("distortion_model");
  if (block.distortion_model) block.record.distortion_model = block.distortion_model->string();
  if ((block.distortion_list = root.optional("distortion_coefficients")))
    block.distortion = read_matrix(*block.distortion_list, 0, 0);
  if (const auto rectification = root.optional("rectification_matrix"))
    block.rectification = read_matrix(*rectification, 3, 3);
  if (const auto projection = root.optional("projection_matrix")) block.projection = read_matrix(*projection, 3, 4);
  check_and_record(block);
  return block;
}

// ROS 2's message layout (`ros2 topic echo --once /camera_info > camera.yaml`): width, height, k, d, r, p as flat
// lists. A message's all-zero r or p (an uncalibrated driver's) means none. Binning and a region of interest
// change which pixels the image has; Vantage renders the full sensor, so they must be off (0 or 1; an empty or
// full-image roi).
CameraInfoBlock read_ros2_camera_info(const YamlMap& root) {
  CameraInfoBlock block{{}, root.required("width"), root.required("height"), {}, {}, {}, {}, {}, {}};
  if (const auto header = root.optional("header")) {
    const YamlMap fields = header->mapping({"stamp", "frame_id", "seq"});
    if (const auto frame = fields.optional("frame_id")) block.record.camera_name = frame->string();
  }
  block.camera_matrix = read_flat_matrix(root.required("k"), 9);
  block.distortion_model = root.optional("distortion_model");
  if (block.distortion_model) block.record.distortion_model = block.distortion_model->string();
  if ((block.distortion_list = root.optional("d"))) block.distortion = read_flat_matrix(*block.distortion_list, 0);
  if (const auto rectification = root.optional("r")) {
    MatrixBlock r = read_flat_matrix(*rectification, 9);
    if (!all_zero(r)) block.rectification = std::move(r);
  }
  if (const auto projection = root.optional("p")) {
    MatrixBlock p = read_flat_matrix(*projection, 12);
    if (!all_zero(p)) block.projection = std::move(p);
  }
  for (const char* key : {"binning_x", "binning_y"})
    if (const auto binning = root.optional(key))
      binning->integer(0, 1, "0 or 1 (Vantage renders the full sensor, without binning)");
  if (const auto roi = root.optional("roi")) {
    const YamlMap fields = roi->mapping({"x_offset", "y_offset", "height", "width", "do_rectify"});
    const long long width = block.width.integer(-1'000'000'000, 1'000'000'000, kImageSide);
    const long long height = block.height.integer(-1'000'000'000, 1'000'000'000, kImageSide);
    for (const char* key : {"x_offset", "y_offset"})
      if (const auto offset = fields.optional(key))
        offset->integer(0, 0, "0 (Vantage renders the full sensor, not a region of interest)");
    for (const auto& [key, full] : {std::pair{"width", width}, std::pair{"height", height}})
      if (const auto side = fields.optional(key))
        if (const long long value = side->integer(0, 1'000'000'000, kImageSide); value != 0 && value != full)
          side->fail("0 or " + std::to_string(full) + " (Vantage renders the full sensor, not a region of interest)");
    if (const auto rectify = fields.optional("do_rectify")) rectify->boolean();
  }
  check_and_record(block);
  return block;
}

// A ROS 2 message names its image size `width` and `height`; ROS 1's file `image_width`.
bool is_ros2_layout(const YamlValue& document) {
  return document.node().IsMap() && document.node()["k"].IsDefined();
}

// The keys of the `vantage:` block of a camera file (camera_io.h).
const std::vector<std::string_view> kVantageBlockKeys = {"near", "far", "min_range", "max_range", "image"};

// Which image of a camera_info the vantage block asks for (`image: raw | rectified`).
enum class RenderedImage { as_file_says, raw, rectified };

bool is_identity(const std::array<double, 9>& matrix) {
  for (std::size_t index = 0; index < 9; ++index)
    if (std::abs(matrix[index] - (index % 4 == 0 ? 1.0 : 0.0)) > 1e-9) return false;
  return true;
}

// The camera that a camera_info block makes Vantage render (see camera_io.h) and, so that Camera::validate's
// verdict on one of its fields names the file's line and field, where each field came from.
class CameraReading {
 public:
  CameraReading(const CameraInfoBlock& block, RenderedImage image, const std::optional<YamlValue>& image_node) {
    camera_.width = block.record.width;
    camera_.height = block.record.height;
    remember("width", block.width);
    remember("height", block.height);
    if (image == RenderedImage::rectified && !block.projection)
      image_node->fail("raw (the rectified image needs a projection_matrix, which this file does not have)");
    if (image == RenderedImage::raw || !block.projection) {
      take_intrinsics(block.camera_matrix, 0, 2, 4, 5);
      read_lens(block);
    } else {
      read_rectified(block);
    }
  }

 private:
  // The raw image: K and its lens.
  void read_lens(const CameraInfoBlock& block) {
    if (!block.distortion || all_zero(*block.distortion)) return;  // a pinhole, whatever the model says
    const MatrixBlock& d = *block.distortion;
    if (!block.distortion_model)
      throw InputError(block.distortion_list->file(), block.distortion_list->line(), "distortion_model", "missing",
                       "plumb_bob or equidistant, the model of the non-zero distortion coefficients");
    const std::string& name = block.record.distortion_model;
    DistortionModel model;
    if (name == "plumb_bob") {
      model = DistortionModel::plumb_bob;  // k1 k2 p1 p2 [k3]
      if (d.values.size() < 4) block.distortion_list->fail(std::to_string(d.values.size()) + " coefficients",
                                                           "4 or 5 coefficients (k1 k2 p1 p2 [k3]) for plumb_bob");
    } else if (name == "equidistant") {
      model = DistortionModel::equidistant;  // k1 k2 k3 k4
      if (d.values.size() != 4) block.distortion_list->fail(std::to_string(d.values.size()) + " coefficients",
                                                            "4 coefficients (k1 k2 k3 k4) for equidistant");
    } else {
      block.distortion_model->fail(
          "plumb_bob or equidistant (the lens models whose pixel rays Vantage traces), or zero distortion");
    }
    const std::size_t most = distortion_coefficient_count(model);
    std::array<double, 5> coefficients{};
    for (std::size_t k = 0; k < d.values.size(); ++k) {
      if (k >= most && d.values[k] != 0.0)
        d.elements[k].fail("0 (" + name + " has " + std::to_string(most) + " coefficients)");
      if (k < most) coefficients[k] = d.values[k];
    }
    camera_.distortion = Distortion(model, coefficients);
    // Camera::validate's verdict on the lens names the coefficients' list (its data line, in ROS 1's layout).
    const YamlValue& first = d.elements.front();
    const std::string list = first.field().substr(0, first.field().rfind('['));
    origin_["distortion_coefficients"] = {first.line(), list, name};
  }

  // The rectified image: P's pinhole.
  void read_rectified(const CameraInfoBlock& block) {
    const bool distorted = block.distortion && !all_zero(*block.distortion);
    const MatrixBlock& p = *block.projection;
    if (!distorted && (!block.rectification || is_identity(block.record.rectification_matrix.value())))
      // Nothing between the raw and the rectified image, so the two matrices describe the same pinhole.
      for (const auto& [p_index, k_index] : std::map<std::size_t, std::size_t>{{0, 0}, {2, 2}, {5, 4}, {6, 5}}) {
        const double k_value = block.camera_matrix.values[k_index];
        if (std::abs(p.values[p_index] - k_value) > 1e-6 * std::max(1.0, std::abs(k_value)))
          p.elements[p_index].fail(quote_number(k_value) + ", as camera_matrix.data[" + std::to_string(k_index) +
                                   "] (with zero distortion and no rectification, P's left 3x3 is K)");
      }
    take_intrinsics(p, 0, 2, 5, 6);
  }

 public:
  void read_vantage_block(const YamlValue& value) {
    const YamlMap block = value.mapping(kVantageBlockKeys);
    // far and max_range may be .inf (no far plane, unlimited recognition range); validate() rules on the rest.
    const std::pair<const char*, double*> fields[] = {{"near", &camera_.near},
                                                      {"far", &camera_.far},
                                                      {"min_range", &camera_.min_range},
                                                      {"max_range", &camera_.max_range}};
    for (const auto& [key, target] : fields)
      if (const auto node = block.optional(key)) {
        *target = node->number_or_infinity();
        remember(key, *node);
      }
  }

  Camera validated(const std::string& path) const {
    try {
      camera_.validate(path);
    } catch (const InputError& error) {
      // Camera::validate names a lens coefficient distortion_coefficients[k]; the file's node is the list.
      const std::string field = error.field().substr(0, error.field().find('['));
      const auto found = origin_.find(field);
      if (found == origin_.end()) throw;
      // distortion_coefficients[k] (a coefficient) keeps its index and value.
      const std::string index = error.field().substr(field.size());
      throw InputError(path, found->second.line, found->second.yaml_name + index,
                       index.empty() ? found->second.text : error.value(), error.expected());
    }
    return camera_;
  }

 private:
  struct Origin {
    int line;
    std::string yaml_name;
    std::string text;
  };

  void take_intrinsics(const MatrixBlock& matrix, std::size_t fx, std::size_t cx, std::size_t fy, std::size_t cy) {
    camera_.fx = matrix.values[fx];
    camera_.cx = matrix.values[cx];
    camera_.fy = matrix.values[fy];
    camera_.cy = matrix.values[cy];
    remember("fx", matrix.elements[fx], " (fx)");
    remember("cx", matrix.elements[cx], " (cx)");
    remember("fy", matrix.elements[fy], " (fy)");
    remember("cy", matrix.elements[cy], " (cy)");
  }

  void remember(const std::string& camera_field, const YamlValue& value, const std::string& note = "") {
    origin_[camera_field] = {value.line(), value.field() + note, value.text()};
  }

  Camera camera_;
  std::map<std::string, Origin> origin_;
};

// A stereo file names its cameras `left` and `right` at the top; a camera_info file never does.
bool is_stereo_file(const YamlValue& document) {
  if (!document.node().IsMap()) return false;
  for (const auto& entry : document.node())
    if (entry.first.IsScalar() && (entry.first.Scalar() == "left" || entry.first.Scalar() == "right")) return true;
  return false;
}

struct StereoFile {
  CameraInfoBlock left, right;
  StereoCalibrationRecord record;
  std::optional<YamlValue> vantage;
};

StereoFile read_stereo_file(const YamlValue& document) {
  const YamlMap root = document.mapping(
      {"left", "right", "extrinsics", "rms_reprojection_error_px", "pairs", "skipped_pairs", "vantage"});
  const auto read_side = [&](const char* side) {
    const YamlValue value = root.required(side);
    CameraInfoBlock block = read_camera_info(value.mapping(kCameraInfoKeys));
    if (!block.projection)
      throw InputError(value.file(), value.line(), value.field() + ".projection_matrix", "missing",
                       "the rectified projection matrix of the " + std::string(side) + " camera");
    return block;
  };
  StereoFile file{read_side("left"), read_side("right"), {}, root.optional("vantage")};
  file.record.left = file.left.record;
  file.record.right = file.right.record;

  const YamlMap extrinsics = root.required("extrinsics").mapping({"rotation", "translation"});
  file.record.rotation = as_array<9>(read_matrix(extrinsics.required("rotation"), 3, 3));
  file.record.translation = as_array<3>(read_matrix(extrinsics.required("translation"), 3, 1));
  file.record.rms_reprojection_error_px = root.required("rms_reprojection_error_px").number();
  if (file.record.rms_reprojection_error_px < 0)
    root.required("rms_reprojection_error_px").fail("an error of 0 pixels or more");
  if (const auto pairs = root.optional("pairs"))
    for (const YamlValue& pair : pairs->list("a list of {name, reprojection_error_px}")) {
      const YamlMap entry = pair.mapping({"name", "reprojection_error_px"});
      const YamlValue error = entry.required("reprojection_error_px");
      file.record.pairs.push_back({entry.required("name").string(), error.number()});
      if (file.record.pairs.back().reprojection_error_px < 0) error.fail("an error of 0 pixels or more");
    }
  if (const auto skipped = root.optional("skipped_pairs"))
    for (const YamlValue& pair : skipped->list("a list of {name, reason}")) {
      const YamlMap entry = pair.mapping({"name", "reason"});
      file.record.skipped_pairs.push_back({entry.required("name").string(), entry.required("reason").string()});
    }
  return file;
}

// The camera of `block` as the optional vantage block (near, far, ranges, image) asks for it.
Camera read_camera(const CameraInfoBlock& block, const std::optional<YamlValue>& vantage, const std::string& path) {
  RenderedImage image = RenderedImage::as_file_says;
  std::optional<YamlValue> image_node;
  if (vantage) {
    // Checked in full by read_vantage_block below; the image is needed first.
    if (vantage->node().IsMap() && vantage->node()["image"].IsDefined()) {
      image_node = vantage->mapping(kVantageBlockKeys).required("image");
      const std::string choice = image_node->string();
      if (choice == "raw") image = RenderedImage::raw;
      else if (choice == "rectified") image = RenderedImage::rectified;
      else image_node->fail("raw (the distorted image, through K and the lens) or rectified (P's pinhole)");
    }
  }
  CameraReading reading(block, image, image_node);
  if (vantage) reading.read_vantage_block(*vantage);
  return reading.validated(path);
}

}  // namespace

Camera load_camera(const std::string& path) {
  const YamlValue document = load_yaml_file(path, "camera file");
  if (is_stereo_file(document)) {
    const StereoFile stereo = read_stereo_file(document);
    return read_camera(stereo.left, stereo.vantage, path);
  }
  std::vector<std::string_view> keys = is_ros2_layout(document) ? kRos2CameraInfoKeys : kCameraInfoKeys;
  keys.push_back("vantage");
  const YamlMap root = document.mapping(keys);
  return read_camera(is_ros2_layout(document) ? read_ros2_camera_info(root) : read_camera_info(root),
                     root.optional("vantage"), path);
}

StereoCalibrationRecord load_stereo_calibration_record(const std::string& path) {
  const StereoFile stereo = read_stereo_file(load_yaml_file(path, "stereo calibration file"));
  // The rendered camera must make sense too, so that a file this accepts is one that --camera accepts.
  read_camera(stereo.left, stereo.vantage, path);
  return stereo.record;
}

std::optional<StereoCalibrationRecord> load_stereo_calibration_record_if_stereo(const std::string& path) {
  if (!is_stereo_file(load_yaml_file(path, "camera file"))) return std::nullopt;
  return load_stereo_calibration_record(path);
}

}  // namespace vantage
