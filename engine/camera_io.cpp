#include "engine/camera_io.h"

#include "engine/error.h"
#include "engine/yaml_fields.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>

namespace vantage {

namespace {

const std::string kImageSide = "an image side of 1 to 16384 pixels";


class CameraFileReader {
 public:
  explicit CameraFileReader(std::string path) : path_(std::move(path)) {}

  Camera read() {
    YAML::Node root = load_root();
    if (!root.IsMap()) throw InputError(path_, yaml_line(root), "document", yaml_text(root), "a camera_info mapping");
    reject_unknown_keys(root, "",
                        {"image_width", "image_height", "camera_name", "camera_matrix", "distortion_model",
                         "distortion_coefficients", "rectification_matrix", "projection_matrix", "vantage"});
    Camera camera;
    camera.width = read_int(required(root, "image_width", ""), "image_width", kImageSide);
    camera.height = read_int(required(root, "image_height", ""), "image_height", kImageSide);
    remember("width", root["image_width"], "image_width");
    remember("height", root["image_height"], "image_height");

    const auto k = read_matrix(required(root, "camera_matrix", ""), "camera_matrix", 3, 3);
    camera.fx = k[0];
    camera.cx = k[2];
    camera.fy = k[4];
    camera.cy = k[5];
    const YAML::Node k_data = root["camera_matrix"]["data"];
    remember("fx", k_data[0], "camera_matrix.data[0] (fx)");
    remember("cx", k_data[2], "camera_matrix.data[2] (cx)");
    remember("fy", k_data[4], "camera_matrix.data[4] (fy)");
    remember("cy", k_data[5], "camera_matrix.data[5] (cy)");
    // The renderer's ray model is ((i − cx)/fx, (j − cy)/fy, 1): anything else in K would be ignored.
    for (const auto& [index, expected] : std::map<int, double>{{1, 0.0}, {3, 0.0}, {6, 0.0}, {7, 0.0}, {8, 1.0}})
      if (k[std::size_t(index)] != expected)
        throw InputError(path_, yaml_line(k_data[index]), "camera_matrix.data[" + std::to_string(index) + "]",
                         yaml_text(k_data[index]),
                         quote_number(expected) + " (Vantage renders pinholes without skew: K = [fx 0 cx; 0 fy cy; 0 0 1])");

    if (const YAML::Node model = root["distortion_model"]; model && !model.IsScalar())
      throw InputError(path_, yaml_line(model), "distortion_model", yaml_text(model), "a model name");
    if (const YAML::Node distortion = root["distortion_coefficients"]) {
      const auto coefficients = read_matrix(distortion, "distortion_coefficients", 0, 0);
      for (std::size_t index = 0; index < coefficients.size(); ++index)
        if (coefficients[index] != 0.0)
          throw InputError(path_, yaml_line(distortion["data"][index]),
                           "distortion_coefficients.data[" + std::to_string(index) + "]",
                           yaml_text(distortion["data"][index]), "0 (Vantage renders ideal pinholes, without distortion)");
    }
    if (const YAML::Node rectification = root["rectification_matrix"])
      read_matrix(rectification, "rectification_matrix", 3, 3);
    if (const YAML::Node projection = root["projection_matrix"]) read_matrix(projection, "projection_matrix", 3, 4);

    if (const YAML::Node block = root["vantage"]) read_vantage_block(block, camera);

    try {
      camera.validate(path_);
    } catch (const InputError& error) {
      const auto found = validated_field_.find(error.field());
      if (found == validated_field_.end()) throw;
      throw InputError(path_, found->second.line, found->second.yaml_name, found->second.text, error.expected());
    }
    return camera;
  }

 private:
  struct Origin {
    int line;
    std::string yaml_name;
    std::string text;
  };

  YAML::Node load_root() {
    std::ifstream stream(path_);
    if (!stream) throw InputError(path_, 0, "file", path_, "a readable camera file");
    try {
      YAML::Node root = YAML::Load(stream);
      if (!root || root.IsNull()) throw InputError(path_, 0, "document", "", "a camera_info mapping (the file is empty)");
      return root;
    } catch (const YAML::Exception& error) {
      throw InputError(path_, error.mark.line >= 0 ? error.mark.line + 1 : 0, "document", error.msg, "well-formed YAML");
    }
  }

  void remember(const std::string& camera_field, const YAML::Node& node, const std::string& yaml_name) {
    validated_field_[camera_field] = {yaml_line(node), yaml_name, yaml_text(node)};
  }

  YAML::Node required(const YAML::Node& parent, const std::string& key, const std::string& prefix) {
    const YAML::Node node = parent[key];
    if (!node) throw InputError(path_, yaml_line(parent), prefix + key, "missing", "the key '" + prefix + key + "'");
    return node;
  }

  void reject_unknown_keys(const YAML::Node& map, const std::string& prefix, const std::set<std::string>& known) {
    for (const auto& item : map) {
      const std::string key = item.first.IsScalar() ? item.first.Scalar() : yaml_text(item.first);
      if (!known.contains(key)) {
        std::string choices;
        for (const auto& name : known) choices += (choices.empty() ? "" : ", ") + name;
        throw InputError(path_, yaml_line(item.first), prefix + key, key, "one of the keys " + choices);
      }
    }
  }

  double read_number(const YAML::Node& node, const std::string& field) {
    double value = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, value))
      throw InputError(path_, yaml_line(node), field, yaml_text(node), "a number");
    return value;
  }

  double read_finite(const YAML::Node& node, const std::string& field) {
    const double value = read_number(node, field);
    if (!std::isfinite(value)) throw InputError(path_, yaml_line(node), field, yaml_text(node), "a finite number");
    return value;
  }

  // The domain (e.g. 1 to 16384 pixels for an image side) is Camera::validate's to rule on; this only makes sure
  // the value is a whole number that survives the conversion to int.
  int read_int(const YAML::Node& node, const std::string& field, const std::string& expected) {
    long long value = 0;
    if (!node.IsScalar() || !YAML::convert<long long>::decode(node, value) || value < -1'000'000'000 ||
        value > 1'000'000'000)
      throw InputError(path_, yaml_line(node), field, yaml_text(node), expected);
    return int(value);
  }

  // rows × cols must match the data length; expected_rows/cols = 0 accepts any shape (distortion has 4, 5, 8,
  // 12 or 14 coefficients depending on the model).
  std::vector<double> read_matrix(const YAML::Node& node, const std::string& name, int expected_rows,
                                  int expected_cols) {
    if (!node.IsMap()) throw InputError(path_, yaml_line(node), name, yaml_text(node), "a mapping {rows, cols, data}");
    reject_unknown_keys(node, name + ".", {"rows", "cols", "data"});
    const YAML::Node rows_node = required(node, "rows", name + ".");
    const YAML::Node cols_node = required(node, "cols", name + ".");
    const YAML::Node data = required(node, "data", name + ".");
    const int rows = read_int(rows_node, name + ".rows", "a whole number of rows");
    const int cols = read_int(cols_node, name + ".cols", "a whole number of columns");
    if (rows < 0 || cols < 0)
      throw InputError(path_, yaml_line(rows < 0 ? rows_node : cols_node), name + (rows < 0 ? ".rows" : ".cols"),
                       yaml_text(rows < 0 ? rows_node : cols_node), "a count >= 0");
    if (expected_rows > 0 && rows != expected_rows)
      throw InputError(path_, yaml_line(rows_node), name + ".rows", yaml_text(rows_node), std::to_string(expected_rows));
    if (expected_cols > 0 && cols != expected_cols)
      throw InputError(path_, yaml_line(cols_node), name + ".cols", yaml_text(cols_node), std::to_string(expected_cols));
    if (!data.IsSequence())
      throw InputError(path_, yaml_line(data), name + ".data", yaml_text(data), "a list of numbers");
    const std::size_t count = std::size_t(rows) * std::size_t(cols);
    if (data.size() != count)
      throw InputError(path_, yaml_line(data), name + ".data", std::to_string(data.size()) + " elements",
                       std::to_string(count) + " elements (rows " + std::to_string(rows) + " x cols " +
                           std::to_string(cols) + ")");
    std::vector<double> values;
    for (std::size_t index = 0; index < count; ++index)
      values.push_back(read_finite(data[index], name + ".data[" + std::to_string(index) + "]"));
    return values;
  }

  void read_vantage_block(const YAML::Node& block, Camera& camera) {
    if (!block.IsMap())
      throw InputError(path_, yaml_line(block), "vantage", yaml_text(block), "a mapping {near, far, min_range, max_range}");
    reject_unknown_keys(block, "vantage.", {"near", "far", "min_range", "max_range"});
    // far and max_range may be .inf (no far plane, unlimited recognition range); validate() rules on the rest.
    const std::pair<const char*, double*> fields[] = {
        {"near", &camera.near}, {"far", &camera.far}, {"min_range", &camera.min_range}, {"max_range", &camera.max_range}};
    for (const auto& [key, target] : fields) {
      if (const YAML::Node node = block[key]) {
        *target = read_number(node, std::string("vantage.") + key);
        remember(key, node, std::string("vantage.") + key);
      }
    }
  }

  std::string path_;
  std::map<std::string, Origin> validated_field_;
};

}  // namespace

Camera load_camera(const std::string& path) { return CameraFileReader(path).read(); }

}  // namespace vantage
