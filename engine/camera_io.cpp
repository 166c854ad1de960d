#include "engine/camera_io.h"

#include "engine/error.h"
#include "engine/yaml_fields.h"

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace vantage {

namespace {

const std::string kImageSide = "an image side of 1 to 16384 pixels";

// A matrix block {rows, cols, data}: its values and, for errors about one of them, its elements.
struct MatrixBlock {
  std::vector<double> values;
  std::vector<YamlValue> elements;
};

class CameraFileReader {
 public:
  explicit CameraFileReader(std::string path) : path_(std::move(path)) {}

  Camera read() {
    const YamlMap root = load_yaml_file(path_, "camera file")
                             .mapping({"image_width", "image_height", "camera_name", "camera_matrix",
                                       "distortion_model", "distortion_coefficients", "rectification_matrix",
                                       "projection_matrix", "vantage"});
    Camera camera;
    // The domain (1 to 16384 pixels a side) is Camera::validate's to rule on; this only makes sure the value is a
    // whole number that survives the conversion to int.
    const YamlValue width = root.required("image_width"), height = root.required("image_height");
    camera.width = int(width.integer(-1'000'000'000, 1'000'000'000, kImageSide));
    camera.height = int(height.integer(-1'000'000'000, 1'000'000'000, kImageSide));
    remember("width", width);
    remember("height", height);

    const MatrixBlock k = read_matrix(root.required("camera_matrix"), 3, 3);
    camera.fx = k.values[0];
    camera.cx = k.values[2];
    camera.fy = k.values[4];
    camera.cy = k.values[5];
    remember("fx", k.elements[0], " (fx)");
    remember("cx", k.elements[2], " (cx)");
    remember("fy", k.elements[4], " (fy)");
    remember("cy", k.elements[5], " (cy)");
    // The renderer's ray model is ((i − cx)/fx, (j − cy)/fy, 1): anything else in K would be ignored.
    for (const auto& [index, expected] : std::map<int, double>{{1, 0.0}, {3, 0.0}, {6, 0.0}, {7, 0.0}, {8, 1.0}})
      if (k.values[std::size_t(index)] != expected)
        k.elements[std::size_t(index)].fail(
            quote_number(expected) + " (Vantage renders pinholes without skew: K = [fx 0 cx; 0 fy cy; 0 0 1])");

    if (const auto model = root.optional("distortion_model")) model->string();
    if (const auto distortion = root.optional("distortion_coefficients")) {
      const MatrixBlock coefficients = read_matrix(*distortion, 0, 0);
      for (std::size_t index = 0; index < coefficients.values.size(); ++index)
        if (coefficients.values[index] != 0.0)
          coefficients.elements[index].fail("0 (Vantage renders ideal pinholes, without distortion)");
    }
    if (const auto rectification = root.optional("rectification_matrix")) read_matrix(*rectification, 3, 3);
    if (const auto projection = root.optional("projection_matrix")) read_matrix(*projection, 3, 4);

    if (const auto block = root.optional("vantage")) read_vantage_block(*block, camera);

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

  // Where a Camera field came from, so that Camera::validate's verdict on it names the file's line and field.
  void remember(const std::string& camera_field, const YamlValue& value, const std::string& note = "") {
    validated_field_[camera_field] = {value.line(), value.field() + note, value.text()};
  }

  // rows × cols must match the data length; expected_rows/cols = 0 accepts any shape (distortion has 4, 5, 8,
  // 12 or 14 coefficients depending on the model).
  static MatrixBlock read_matrix(const YamlValue& value, int expected_rows, int expected_cols) {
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
                std::to_string(count) + " elements (rows " + std::to_string(rows) + " x cols " +
                    std::to_string(cols) + ")");
    for (const YamlValue& element : block.elements) block.values.push_back(element.number());
    return block;
  }

  void read_vantage_block(const YamlValue& value, Camera& camera) {
    const YamlMap block = value.mapping({"near", "far", "min_range", "max_range"});
    // far and max_range may be .inf (no far plane, unlimited recognition range); validate() rules on the rest.
    const std::pair<const char*, double*> fields[] = {
        {"near", &camera.near}, {"far", &camera.far}, {"min_range", &camera.min_range}, {"max_range", &camera.max_range}};
    for (const auto& [key, target] : fields)
      if (const auto node = block.optional(key)) {
        *target = node->number_or_infinity();
        remember(key, *node);
      }
  }

  std::string path_;
  std::map<std::string, Origin> validated_field_;
};

}  // namespace

Camera load_camera(const std::string& path) { return CameraFileReader(path).read(); }

}  // namespace vantage
