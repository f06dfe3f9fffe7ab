// The user's own marker: a grey PNG printed at a given width (family image).
#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.h"
#include "core/file_io.h"
#include "scene/module_grid.h"

namespace ringsim {
namespace {

std::string Base64(const std::string& bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (static_cast<uint8_t>(bytes[i]) << 16) |
                       (static_cast<uint8_t>(bytes[i + 1]) << 8) | static_cast<uint8_t>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    uint32_t v = static_cast<uint8_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// Texel coordinates (u right, v down, centres at integers) and the marker plane (x right, y
// up, origin at the image centre) are related by x = (u + 0.5) p - hx, y = hy - (v + 0.5) p.
class ImageMarker : public MarkerModel {
 public:
  ImageMarker(const MarkerSpec& spec)
      : id_(spec.id),
        size_m_(spec.size_m),
        path_(spec.image_path),
        texture_(spec.image),
        pitch_m_(spec.size_m / texture_->width()),
        half_(0.5 * spec.size_m, 0.5 * pitch_m_ * texture_->height()) {
    for (const ImageKeypoint& k : spec.image_keypoints) {
      keypoints_.push_back({k.name, {(k.image_px.x() + 0.5) * pitch_m_ - half_.x(),
                                     half_.y() - (k.image_px.y() + 0.5) * pitch_m_, 0.0}});
    }
  }

  std::string family() const override { return "image"; }
  std::string variant() const override { return path_; }
  int id() const override { return id_; }
  double size_m() const override { return size_m_; }
  Eigen::Vector2d HalfExtent_m() const override { return half_; }

  // Ink where the texel is darker than mid grey (the command line's and the masks' answer;
  // the renderer asks InkCoverage).
  bool IsInk(const Eigen::Vector2d& p) const override {
    const Eigen::Vector2d t = ToTexel(p);
    return texture_->At(t.x(), t.y(), /*outside=*/1.0) < 0.5;
  }

  bool Textured() const override { return true; }

  double InkCoverage(const Eigen::Vector2d& p, const Eigen::Vector2d& half_box_m) const override {
    const Eigen::Vector2d lo = ToTexel(p + Eigen::Vector2d(-half_box_m.x(), half_box_m.y()));
    const Eigen::Vector2d hi = ToTexel(p + Eigen::Vector2d(half_box_m.x(), -half_box_m.y()));
    return 1.0 - texture_->BoxMean(lo.x(), lo.y(), hi.x(), hi.y(), /*outside=*/1.0);
  }

  std::vector<NamedPoint3d> Keypoints() const override { return keypoints_; }

  // The file itself, embedded as a PNG data URI, stretched over the sheet and drawn with
  // hard texel edges (no smoothing between texels).
  std::string SvgInk_mm() const override {
    return "<image x=\"0\" y=\"0\" width=\"" + SvgNumber(2e3 * half_.x()) + "\" height=\"" +
           SvgNumber(2e3 * half_.y()) +
           "\" preserveAspectRatio=\"none\" image-rendering=\"pixelated\" "
           "style=\"image-rendering:pixelated\" href=\"data:image/png;base64," +
           Base64(ReadFileBytes(path_)) + "\"/>\n";
  }

 private:
  Eigen::Vector2d ToTexel(const Eigen::Vector2d& p) const {
    return {(p.x() + half_.x()) / pitch_m_ - 0.5, (half_.y() - p.y()) / pitch_m_ - 0.5};
  }

  int id_;
  double size_m_;
  std::string path_;
  std::shared_ptr<const ImageTexture> texture_;
  double pitch_m_;
  Eigen::Vector2d half_;
  std::vector<NamedPoint3d> keypoints_;
};

}  // namespace

std::shared_ptr<const MarkerModel> MakeImageMarker(const MarkerSpec& spec, const std::string& file,
                                                   const std::string& prefix) {
  if (!spec.image) {
    throw Error(file, MarkerKeyName(prefix, "image"), "family image needs an image (a PNG file)");
  }
  const double w = spec.image->width(), h = spec.image->height();
  std::set<std::string> names;
  for (size_t k = 0; k < spec.image_keypoints.size(); ++k) {
    const ImageKeypoint& point = spec.image_keypoints[k];
    const std::string key = MarkerKeyName(prefix, "keypoints") + "[" + std::to_string(k) + "]";
    if (point.name.empty()) throw Error(file, key + ".name", "must not be empty");
    if (!names.insert(point.name).second) {
      throw Error(file, key + ".name", "'" + point.name + "' given twice");
    }
    const Eigen::Vector2d& p = point.image_px;
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || p.x() < -0.5 || p.y() < -0.5 ||
        p.x() > w - 0.5 || p.y() > h - 0.5) {
      throw Error(file, key + ".image_px",
                  "must lie on the image, [-0.5, " + SvgNumber(w - 0.5) + "] x [-0.5, " +
                      SvgNumber(h - 0.5) + "] px (pixel centres at integers)");
    }
  }
  return std::make_shared<ImageMarker>(spec);
}

}  // namespace ringsim
