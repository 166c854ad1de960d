#include "engine/figure.h"

#include "engine/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace vantage::figure {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// A tick label: as few decimals as the step needs.
std::string tick_text(double value, double step) {
  const int decimals = std::clamp(int(std::ceil(-std::log10(step) - 1e-9)), 0, 6);
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, std::abs(value) < 1e-12 ? 0.0 : value);
  return text;
}

}  // namespace

cv::Vec3b viridis(double t) {
  // One lookup table made once: OpenCV's own colour map applied to the 256 grey levels.
  static const cv::Mat table = [] {
    cv::Mat ramp(1, 256, CV_8UC1), coloured;
    for (int k = 0; k < 256; ++k) ramp.at<std::uint8_t>(0, k) = std::uint8_t(k);
    cv::applyColorMap(ramp, coloured, cv::COLORMAP_VIRIDIS);
    return coloured;
  }();
  const int k = std::isfinite(t) ? int(std::lround(std::clamp(t, 0.0, 1.0) * 255)) : 0;
  return table.at<cv::Vec3b>(0, k);
}

void put_text(cv::Mat& image, const std::string& text, cv::Point at, double scale, const cv::Scalar& colour,
              int thickness) {
  cv::putText(image, text, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

cv::Size text_size(const std::string& text, double scale, int thickness) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, thickness, &baseline);
}

int readable_scale(int pixels) {
  constexpr int kReadableWidth = 480;
  pixels = std::max(pixels, 1);
  return std::max(1, (kReadableWidth + pixels - 1) / pixels);
}

double nice_step(double span, int parts) {
  if (!(span > 0) || parts < 1) return 1.0;
  const double raw = span / parts, power = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double factor : {1.0, 2.0, 5.0, 10.0})
    if (factor * power >= raw) return factor * power;
  return 10 * power;
}

cv::Mat legend_strip(const std::vector<LegendItem>& items, int width, double text_scale) {
  const int row_height = int(std::lround(28 * text_scale / 0.4)), mark = row_height / 2, gap = 14;
  // Lay the items out in rows first, to know the height.
  std::vector<std::vector<const LegendItem*>> rows(1);
  int x = gap;
  for (const LegendItem& item : items) {
    const int item_width = mark + 6 + text_size(item.text, text_scale).width + gap;
    if (x + item_width > width && !rows.back().empty()) rows.emplace_back(), x = gap;
    rows.back().push_back(&item);
    x += item_width;
  }
  cv::Mat strip(int(rows.size()) * row_height + 6, width, CV_8UC3, colour::white);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    int left = gap;
    const int middle = int(r) * row_height + row_height / 2 + 3;
    for (const LegendItem* item : rows[r]) {
      const cv::Rect box(left, middle - mark / 2, mark, mark);
      switch (item->mark) {
        case LegendItem::Mark::swatch:
          cv::rectangle(strip, box, item->colour, cv::FILLED);
          cv::rectangle(strip, box, colour::dark_grey, 1);
          break;
        case LegendItem::Mark::outline: cv::rectangle(strip, box, item->colour, 2); break;
        case LegendItem::Mark::line:
          cv::line(strip, {left, middle}, {left + mark, middle}, item->colour, 2, cv::LINE_AA);
          break;
        case LegendItem::Mark::dot: cv::circle(strip, {left + mark / 2, middle}, mark / 3, item->colour, cv::FILLED, cv::LINE_AA); break;
        case LegendItem::Mark::none: break;
      }
      put_text(strip, item->text, {left + mark + 6, middle + int(4 * text_scale / 0.4)}, text_scale);
      left += mark + 6 + text_size(item->text, text_scale).width + gap;
    }
  }
  return strip;
}

cv::Mat colour_bar(int height, double lo, double hi, const std::string& label) {
  const int bar_width = 14, left = 8, top = 22;
  const int width = std::max(left + bar_width + 60, text_size(label, 0.38).width + 10);
  cv::Mat out(height + top + 12, width, CV_8UC3, colour::white);
  put_text(out, label, {4, 14}, 0.38);
  for (int row = 0; row < height; ++row) {
    const double t = 1.0 - double(row) / std::max(1, height - 1);
    cv::line(out, {left, top + row}, {left + bar_width - 1, top + row}, cv::Scalar(viridis(t)), 1);
  }
  cv::rectangle(out, cv::Rect(left, top, bar_width, height), colour::dark_grey, 1);
  if (hi != lo) {
    const double low = std::min(lo, hi), high = std::max(lo, hi), step = nice_step(high - low, 6);
    for (double v = std::ceil(low / step) * step; v <= high + 1e-9 * step; v += step) {
      const double t = (v - lo) / (hi - lo);  // 0 at the bottom
      const int y = top + int(std::lround((1 - t) * (height - 1)));
      cv::line(out, {left + bar_width, y}, {left + bar_width + 4, y}, colour::black, 1);
      put_text(out, tick_text(v, step), {left + bar_width + 7, y + 4}, 0.35);
    }
  } else {
    put_text(out, tick_text(lo, 1), {left + bar_width + 7, top + height / 2}, 0.35);
  }
  return out;
}

MapFigure::MapFigure(std::string title, const Eigen::Vector2d& origin, double cell_m, int nx, int ny,
                     int pixels_per_cell)
    : MapFigure(std::move(title), origin, Eigen::Vector2d(cell_m, cell_m), nx, ny, pixels_per_cell) {}

MapFigure::MapFigure(std::string title, const Eigen::Vector2d& origin, const Eigen::Vector2d& cell_m, int nx, int ny,
                     int pixels_per_cell)
    : title_(std::move(title)), origin_(origin), cell_m_(cell_m), nx_(nx), ny_(ny) {
  if (nx < 1 || ny < 1 || pixels_per_cell < 1 || !(cell_m.x() > 0) || !(cell_m.y() > 0))
    throw std::invalid_argument("MapFigure: a grid of at least one cell with a positive cell size");
  scale_ = {pixels_per_cell, std::max(1, int(std::lround(pixels_per_cell * cell_m.y() / cell_m.x())))};
  plot_ = cv::Mat(ny * scale_.y(), nx * scale_.x(), CV_8UC3, colour::white);
}

cv::Point MapFigure::pixel(const Eigen::Vector2d& xy) const {
  const Eigen::Vector2d cells = (xy - origin_).cwiseQuotient(cell_m_);
  return {int(std::lround(cells.x() * scale_.x())), int(std::lround((ny_ - cells.y()) * scale_.y()))};
}

cv::Rect MapFigure::cell(int x, int y) const {
  return {x * scale_.x(), (ny_ - 1 - y) * scale_.y(), scale_.x(), scale_.y()};
}

void MapFigure::fill_cell(int x, int y, const cv::Scalar& colour) { cv::rectangle(plot_, cell(x, y), colour, cv::FILLED); }

void MapFigure::set_colour_bar(double lo, double hi, std::string label) { colour_bar_ = ColourBar{lo, hi, std::move(label)}; }

cv::Mat MapFigure::compose() const {
  const int left = 58, bottom = 40, top = subtitle_.empty() ? 28 : 44;
  const cv::Mat bar = colour_bar_ ? colour_bar(plot_.rows, colour_bar_->lo, colour_bar_->hi, colour_bar_->label) : cv::Mat();
  const int right = colour_bar_ ? bar.cols + 8 : 16;
  const int width = left + plot_.cols + right;
  cv::Mat page(top + plot_.rows + bottom, width, CV_8UC3, colour::white);
  plot_.copyTo(page(cv::Rect(left, top, plot_.cols, plot_.rows)));
  cv::rectangle(page, cv::Rect(left - 1, top - 1, plot_.cols + 2, plot_.rows + 2), colour::black, 1);
  put_text(page, title_, {8, 18}, 0.5);
  if (!subtitle_.empty()) put_text(page, subtitle_, {8, 36}, 0.38, colour::dark_grey);

  // Axes in metres: ticks on multiples of a 1-2-5 step along the bottom (x) and the left (y).
  const double span_x = nx_ * cell_m_.x(), span_y = ny_ * cell_m_.y();
  const double step = nice_step(std::max(span_x, span_y), std::max(2, std::min(8, plot_.cols / 70)));
  for (double x = std::ceil(origin_.x() / step) * step; x <= origin_.x() + span_x + 1e-9; x += step) {
    const int px = left + pixel({x, origin_.y()}).x;
    cv::line(page, {px, top + plot_.rows}, {px, top + plot_.rows + 4}, colour::black, 1);
    const std::string text = tick_text(x, step);
    put_text(page, text, {px - text_size(text, 0.35).width / 2, top + plot_.rows + 16}, 0.35);
  }
  for (double y = std::ceil(origin_.y() / step) * step; y <= origin_.y() + span_y + 1e-9; y += step) {
    const int py = top + pixel({origin_.x(), y}).y;
    cv::line(page, {left - 5, py}, {left - 1, py}, colour::black, 1);
    const std::string text = tick_text(y, step);
    put_text(page, text, {left - 8 - text_size(text, 0.35).width, py + 4}, 0.35);
  }
  put_text(page, "x (m)", {left + plot_.cols / 2 - 14, top + plot_.rows + 32}, 0.38);
  {
    // The y axis's title turned to run up the axis, as in any plot.
    const cv::Size size = text_size("y (m)", 0.38);
    cv::Mat label(size.height + 6, size.width + 4, CV_8UC3, colour::white), turned;
    put_text(label, "y (m)", {2, size.height + 2}, 0.38);
    cv::rotate(label, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int y = std::clamp(top + plot_.rows / 2 - turned.rows / 2, 0, page.rows - turned.rows);
    turned.copyTo(page(cv::Rect(2, y, turned.cols, turned.rows)));
  }

  // A scale bar in the plot's bottom-left corner, on a white box so that it reads over any colour.
  const double length = nice_step(span_x, 8);  // a tenth to a quarter of the width
  const int bar_px = int(std::lround(length / cell_m_.x() * scale_.x()));
  if (bar_px >= 8 && bar_px + 24 < plot_.cols) {
    const std::string text = tick_text(length, length) + " m";
    const int box_w = std::max(bar_px, text_size(text, 0.35).width) + 12;
    const cv::Rect box(left + 6, top + plot_.rows - 30, box_w, 24);
    cv::rectangle(page, box, colour::white, cv::FILLED);
    cv::rectangle(page, box, colour::dark_grey, 1);
    cv::rectangle(page, cv::Rect(box.x + 6, box.y + 16, bar_px, 4), colour::black, cv::FILLED);
    put_text(page, text, {box.x + 6, box.y + 12}, 0.35);
  }
  if (colour_bar_) bar.copyTo(page(cv::Rect(left + plot_.cols + 8, top - 22, bar.cols, bar.rows)));
  if (legend_.empty()) return page;
  cv::Mat legend = legend_strip(legend_, width), out;
  cv::vconcat(page, legend, out);
  return out;
}

std::string MapFigure::encode_png() const { return figure::encode_png(compose()); }

// Through the engine's own libpng writer rather than OpenCV's imgcodecs, whose dependencies (GDAL, codecs, ...)
// would be the engine's only reason to need that module: without it the engine and `vantage_engine_bench` carry a
// fraction of the shared libraries to a GPU machine (bench/gpu_bundle.sh).
std::string encode_png(const cv::Mat& image) {
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3) || image.empty())
    throw std::invalid_argument("figure::encode_png: an 8-bit grey or BGR picture, not type " +
                                std::to_string(image.type()) + " of " + std::to_string(image.cols) + " x " +
                                std::to_string(image.rows));
  const std::size_t n = std::size_t(image.rows) * std::size_t(image.cols);
  if (image.channels() == 1) {
    std::vector<std::uint8_t> grey(n);
    for (int y = 0; y < image.rows; ++y)
      std::copy_n(image.ptr<std::uint8_t>(y), image.cols, grey.begin() + std::ptrdiff_t(y) * image.cols);
    return encode_grey_png(image.cols, image.rows, grey);
  }
  std::vector<Rgb> rgb(n);
  for (int y = 0; y < image.rows; ++y) {
    const cv::Vec3b* row = image.ptr<cv::Vec3b>(y);
    for (int x = 0; x < image.cols; ++x)
      rgb[std::size_t(y) * std::size_t(image.cols) + std::size_t(x)] = {row[x][2], row[x][1], row[x][0]};
  }
  return encode_rgb_png(image.cols, image.rows, rgb);
}

}  // namespace vantage::figure
