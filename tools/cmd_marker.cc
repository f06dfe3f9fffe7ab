// `ringsim marker`: a printable marker, as SVG at exact millimetres or PNG at a given dpi.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <utility>
#include <string>

#include "core/error.h"
#include "core/file_io.h"
#include "core/image.h"
#include "render/image_io.h"
#include "core/marker_geometry.h"
#include "scene/marker_model.h"
#include "tools/commands.h"

namespace ringsim::tools {
namespace {

constexpr double kMmPerInch = 25.4;
constexpr int kMaxPngSidePx = 20000;  // 400 MP at most: refuse before allocating
constexpr int kSubsamples = 4;        // per pixel side: 16 stratified IsInk samples

struct MarkerOptions {
  std::string family = "ring";
  int id = 0;
  double size_mm = 0;
  std::string out;
  double dpi = 600;
  std::string dictionary;
  std::string tag_family;
  std::string squares;
  std::string image;
  double square_mm = 0;
  double marker_mm = 0;
};

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string Extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return Lower(path.substr(dot));
}

// "X,Y" -> two integers >= 2.
void ParseSquares(const std::string& text, MarkerSpec* spec) {
  int x = 0, y = 0;
  char comma = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> x >> comma >> y) || comma != ',' || (in >> extra)) {
    throw Error("", "--squares", "expected X,Y (two integers, e.g. 7,6), got '" + text + "'");
  }
  spec->squares_x = x;
  spec->squares_y = y;
}

// Size of the sheet in mm (quiet zone included).
Eigen::Vector2d SheetSize_mm(const MarkerModel& model) { return 2e3 * model.HalfExtent_m(); }

// The ring id's t (E = A + t (F - A), DESIGN §3), as printed: two decimals, the code book's.
std::string RingTText(int id) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%.2f", RingCodeBookT()[static_cast<size_t>(id)]);
  return buf;
}

std::string MakeSvg(const MarkerModel& model, const MarkerSpec& spec) {
  const Eigen::Vector2d size_mm = SheetSize_mm(model);
  std::string comment = "ringsim marker: family " + model.family() + ", id " +
                        std::to_string(model.id()) + ", size " + FormatSvgMm(model.size_m() * 1e3) +
                        " mm";
  if (model.family() == "ring") comment += ", t " + RingTText(model.id());
  if (model.family() == "aruco") comment += ", dictionary " + spec.dictionary;
  if (model.family() == "apriltag") comment += ", tag family " + spec.tag_family;
  if (model.family() == "image") {
    // An XML comment may not hold "--": a path that does is written with "- -".
    std::string path = spec.image_path;
    for (size_t at = path.find("--"); at != std::string::npos; at = path.find("--", at)) {
      path.replace(at, 2, "- -");
    }
    comment += ", image " + path;
  }
  if (model.family() == "charuco") {
    comment += ", " + std::to_string(spec.squares_x) + " x " + std::to_string(spec.squares_y) +
               " squares of " + FormatSvgMm(model.size_m() * 1e3 / spec.squares_x) + " mm, markers " +
               FormatSvgMm(model.size_m() * 1e3 / spec.squares_x * spec.marker_ratio) +
               " mm, dictionary " + spec.dictionary;
  }
  if (model.family() == "checkerboard") {
    comment +=
        ", " + std::to_string(spec.squares_x) + " x " + std::to_string(spec.squares_y) + " squares";
  }
  comment += "; sheet " + FormatSvgMm(size_mm.x()) + " x " + FormatSvgMm(size_mm.y()) +
             " mm including the white quiet zone. Print at 100 % (no fit to page).";
  return MarkerSvgDocument(model, comment);
}

// The sheet at `dpi`, pixel pitch exactly 25.4 mm / dpi, centred; each pixel is the
// fraction of paper among kSubsamples^2 stratified IsInk samples (ink 0, paper 255), or, for
// a textured print (family image), one minus its ink coverage over the pixel.
ImageU8 Rasterise(const MarkerModel& model, double dpi) {
  const Eigen::Vector2d size_mm = SheetSize_mm(model);
  const double pitch_m = kMmPerInch / dpi * 1e-3;
  const long width = std::lround(size_mm.x() / kMmPerInch * dpi);
  const long height = std::lround(size_mm.y() / kMmPerInch * dpi);
  if (width < 1 || height < 1 || width > kMaxPngSidePx || height > kMaxPngSidePx) {
    throw Error("", "--dpi",
                "the sheet would be " + std::to_string(width) + " x " + std::to_string(height) +
                    " px; expected 1.." + std::to_string(kMaxPngSidePx) + " px per side");
  }
  ImageU8 image(static_cast<int>(width), static_cast<int>(height));
  // Pixel (u, v) centre -> marker point; image row 0 is the top of the sheet (largest y).
  const double x0 = -0.5 * width * pitch_m, y0 = 0.5 * height * pitch_m;
  const double step = pitch_m / kSubsamples;
  for (int v = 0; v < height; ++v) {
    uint8_t* row = image.row(v);
    for (int u = 0; u < width; ++u) {
      if (model.Textured()) {
        const Eigen::Vector2d centre(x0 + (u + 0.5) * pitch_m, y0 - (v + 0.5) * pitch_m);
        const double coverage =
            model.InkCoverage(centre, Eigen::Vector2d::Constant(0.5 * pitch_m));
        row[u] = static_cast<uint8_t>(std::lround(255.0 * (1.0 - coverage)));
        continue;
      }
      int paper = 0;
      for (int j = 0; j < kSubsamples; ++j) {
        const double y = y0 - v * pitch_m - (j + 0.5) * step;
        for (int i = 0; i < kSubsamples; ++i) {
          const double x = x0 + u * pitch_m + (i + 0.5) * step;
          paper += model.IsInk({x, y}) ? 0 : 1;
        }
      }
      row[u] = static_cast<uint8_t>(std::lround(255.0 * paper / (kSubsamples * kSubsamples)));
    }
  }
  return image;
}

void RunMarker(const MarkerOptions& options, const CLI::App& command) {
  MarkerSpec spec;
  spec.family = options.family;
  spec.id = options.id;
  auto given = [&](const char* flag) { return command.count(flag) > 0; };
  if (options.family == "charuco") {
    // The board's size follows from its squares: --square-mm and --marker-mm, not --size-mm.
    if (given("--size-mm")) throw Error("", "--size-mm", "a ChArUco board takes --square-mm and --marker-mm");
    for (const auto& [flag, value] : {std::pair<const char*, double>{"--square-mm", options.square_mm},
                                      {"--marker-mm", options.marker_mm}}) {
      if (!given(flag)) throw Error("", flag, "is required for --family charuco");
      if (!(value > 0) || !std::isfinite(value)) throw Error("", flag, "must be > 0 mm");
    }
    if (!(options.marker_mm < options.square_mm)) {
      throw Error("", "--marker-mm", "must be below --square-mm");
    }
  } else {
    if (!given("--size-mm")) throw Error("", "--size-mm", "is required");
    if (!(options.size_mm > 0) || !std::isfinite(options.size_mm)) {
      throw Error("", "--size-mm", "must be > 0 mm");
    }
    spec.size_m = options.size_mm * 1e-3;
  }
  auto only_for = [&](const char* flag, const char* family) {
    if (given(flag) && options.family != family) {
      throw Error("", flag, std::string("only applies to --family ") + family);
    }
  };
  auto only_for_either = [&](const char* flag, const char* a, const char* b) {
    if (given(flag) && options.family != a && options.family != b) {
      throw Error("", flag, std::string("only applies to --family ") + a + " or " + b);
    }
  };
  only_for_either("--dictionary", "aruco", "charuco");
  only_for("--tag-family", "apriltag");
  only_for_either("--squares", "checkerboard", "charuco");
  only_for("--square-mm", "charuco");
  only_for("--marker-mm", "charuco");
  only_for("--image", "image");
  if (given("--dictionary")) spec.dictionary = options.dictionary;
  if (given("--tag-family")) spec.tag_family = options.tag_family;
  if (given("--squares")) ParseSquares(options.squares, &spec);
  if (options.family == "charuco") {
    spec.size_m = options.square_mm * spec.squares_x * 1e-3;
    spec.marker_ratio = options.marker_mm / options.square_mm;
  }
  if (options.family == "image") {
    if (!given("--image")) throw Error("", "--image", "is required for --family image");
    spec.image_path = options.image;
    spec.image = std::make_shared<const ImageTexture>(ReadGreyPngTexture(options.image, "", "--image"));
  }

  const std::string ext = Extension(options.out);
  if (ext != ".svg" && ext != ".png") {
    throw Error("", "--out",
                "expected a file name ending in .svg or .png, got '" + options.out + "'");
  }
  if (ext == ".png" && !(options.dpi > 0 && options.dpi <= 1e5)) {
    throw Error("", "--dpi", "must be in (0, 100000]");
  }
  const auto model = CreateMarkerModel(spec, "", "--");
  if (ext == ".svg") {
    WriteFileAtomic(options.out, MakeSvg(*model, spec));
  } else {
    WritePng8WithDpi(options.out, Rasterise(*model, options.dpi), options.dpi);
  }
  const Eigen::Vector2d size_mm = SheetSize_mm(*model);
  const std::string t = model->family() == "ring" ? " (t " + RingTText(model->id()) + ")" : "";
  std::printf("%s: %s id %d%s, %s mm, sheet %s x %s mm\n", options.out.c_str(),
              model->family().c_str(), model->id(), t.c_str(), FormatSvgMm(model->size_m() * 1e3).c_str(),
              FormatSvgMm(size_mm.x()).c_str(), FormatSvgMm(size_mm.y()).c_str());
}

}  // namespace

void AddMarkerCommand(CLI::App& app) {
  auto options = std::make_shared<MarkerOptions>();
  CLI::App* command = app.add_subcommand(
      "marker",
      "Write a printable marker: SVG at exact millimetres or PNG at --dpi. The sheet includes the "
      "white quiet zone; size is the family's size rule (ring: white square; apriltag/aruco: outer "
      "edge of the black border; checkerboard: square size x squares across; charuco: --square-mm and "
      "--marker-mm; image: the image's printed width).");
  command->add_option("--family", options->family,
                      "ring | apriltag | aruco | checkerboard | charuco | image")
      ->capture_default_str();
  command->add_option("--id", options->id, "Marker id in the family's code book")
      ->capture_default_str();
  command->add_option("--size-mm", options->size_mm,
                      "Marker size in mm (family size rule; image: the printed width)");
  command->add_option("--out", options->out, "Output FILE.svg or FILE.png")->required();
  command->add_option("--dpi", options->dpi, "PNG resolution, dots per inch")
      ->capture_default_str();
  command->add_option("--dictionary", options->dictionary,
                      "aruco, charuco: OpenCV dictionary name (default DICT_4X4_50)");
  command->add_option("--tag-family", options->tag_family,
                      "apriltag: libapriltag family (default tag36h11)");
  command->add_option("--squares", options->squares,
                      "checkerboard, charuco: X,Y squares (default 7,6)");
  command->add_option("--square-mm", options->square_mm, "charuco: square side in mm");
  command->add_option("--marker-mm", options->marker_mm, "charuco: marker side in mm");
  command->add_option("--image", options->image,
                      "image: a grey or black-and-white PNG, printed --size-mm wide");
  command->callback([options, command] { RunMarker(*options, *command); });
}

}  // namespace ringsim::tools
