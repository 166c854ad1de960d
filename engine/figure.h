// Pictures people read without the code beside them, drawn with OpenCV: a colour-blind-safe palette (Okabe and
// Ito's eight colours), colour-mapped values with a colour bar, and top-down maps with axes in metres, a scale bar,
// a title and a legend naming every mark. The label renders (engine/image_io.h) and the planners' maps use them.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <optional>
#include <string>
#include <vector>

namespace vantage::figure {

// Okabe–Ito, as OpenCV's BGR: distinguishable with every common colour-vision deficiency.
namespace colour {
inline const cv::Scalar black(0, 0, 0), orange(0, 159, 230), sky_blue(233, 180, 86), bluish_green(115, 158, 0),
    yellow(66, 228, 240), blue(178, 114, 0), vermillion(0, 94, 213), reddish_purple(167, 121, 204),
    grey(170, 170, 170), dark_grey(80, 80, 80), light_grey(228, 228, 228), white(255, 255, 255);
}  // namespace colour

// cv::COLORMAP_VIRIDIS (perceptually uniform, colour-blind safe) at t in [0, 1], as BGR.
cv::Vec3b viridis(double t);

// Text in OpenCV's Hershey simplex font, anti-aliased; `scale` 0.4 is about 9 px high.
void put_text(cv::Mat& image, const std::string& text, cv::Point baseline_left, double scale = 0.4,
              const cv::Scalar& colour = colour::black, int thickness = 1);
cv::Size text_size(const std::string& text, double scale = 0.4, int thickness = 1);

// One entry of a legend: how the mark looks and what it means.
struct LegendItem {
  enum class Mark { swatch, line, dot, outline, none };  // none: a note, text only
  Mark mark = Mark::swatch;
  cv::Scalar colour;
  std::string text;
};

// A strip `width` wide with the items in rows (as many per row as fit), dark text on white.
cv::Mat legend_strip(const std::vector<LegendItem>& items, int width, double text_scale = 0.4);

// The whole factor that scales `pixels` (an image's or a grid's widest side) up to the width a legend and axes
// need to be read (about 480 px); 1 for anything that wide already.
int readable_scale(int pixels);

// The 1-2-5 step that cuts `span` into about `parts` parts.
double nice_step(double span, int parts);

// A top-down map of the cells [0, nx) × [0, ny) of a grid whose cell (0, 0) has its south-west corner at `origin`
// (m) and whose cells are `cell_m` wide: north up, `pixels_per_cell` pixels a cell. Draw into plot() (cell() and
// pixel() map cells and metres to its pixels), then encode_png() frames it: the title above, x and y axes in
// metres, a scale bar, an optional colour bar at the right, and the legend below.
class MapFigure {
 public:
  MapFigure(std::string title, const Eigen::Vector2d& origin, double cell_m, int nx, int ny, int pixels_per_cell);
  // Cells of their own width and height (m); pixels_per_cell across, and along y as many as keep metres square.
  MapFigure(std::string title, const Eigen::Vector2d& origin, const Eigen::Vector2d& cell_m, int nx, int ny,
            int pixels_per_cell);

  cv::Mat& plot() { return plot_; }
  int pixels_per_cell() const { return scale_.x(); }
  // The plot's pixel at metric (x, y).
  cv::Point pixel(const Eigen::Vector2d& xy) const;
  // The plot's rectangle of cell (x, y).
  cv::Rect cell(int x, int y) const;
  void fill_cell(int x, int y, const cv::Scalar& colour);

  // A vertical viridis bar with `lo` at the bottom (viridis 0) and `hi` at the top (viridis 1), either way round,
  // its ticks and `label` (units included).
  void set_colour_bar(double lo, double hi, std::string label);
  void add_legend(LegendItem item) { legend_.push_back(std::move(item)); }
  // A line of small text under the title (what was plotted, e.g. "level 3: camera height 1.40 m").
  void set_subtitle(std::string text) { subtitle_ = std::move(text); }

  cv::Mat compose() const;  // BGR
  std::string encode_png() const;

 private:
  std::string title_, subtitle_;
  Eigen::Vector2d origin_, cell_m_;
  int nx_, ny_;
  Eigen::Vector2i scale_;  // pixels per cell along x and y
  cv::Mat plot_;
  struct ColourBar {
    double lo, hi;
    std::string label;
  };
  std::optional<ColourBar> colour_bar_;
  std::vector<LegendItem> legend_;
};

// PNG bytes of an 8-bit BGR or grey picture (any other type: std::invalid_argument).
std::string encode_png(const cv::Mat& image);

// A vertical colour bar `height` pixels tall, `lo` at the bottom and `hi` at the top (either way round), with
// ticks and a label, ready to paste beside a picture (white ground).
cv::Mat colour_bar(int height, double lo, double hi, const std::string& label);

}  // namespace vantage::figure
