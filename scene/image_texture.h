// A grey texture read from a PNG, sampled by exact box filtering (a summed-area table).
//
// The texture is piecewise constant: texel (i, j) (column i, row j, row 0 at the top) covers
// [i - 0.5, i + 0.5] x [j - 0.5, j + 0.5] in texel coordinates, pixel centres at integers as
// everywhere in ringsim (DESIGN §2); the whole texture covers [-0.5, W - 0.5] x [-0.5, H - 0.5].
// Values are in [0, 1]: 0 black, 1 white (the file's grey level over its maximum).
//
// BoxMean integrates that function exactly over any axis-aligned box: the integral from the
// texture's corner to (x, y) is bilinear inside each texel, so it is the bilinear
// interpolation of the summed-area table at the texel corners (Crow 1984, "Summed-area tables
// for texture mapping"). A renderer that filters each sample's footprint with it has no
// aliasing at any distance and keeps the image's mean exact. It knows nothing of markers, so
// backgrounds and other printed surfaces can use it too.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/image_header.h"

namespace ringsim {

class ImageTexture {
 public:
  // From values in [0, 1] (checked: a value outside is a bug of the caller).
  explicit ImageTexture(const ImageF& values);

  int width() const { return width_; }
  int height() const { return height_; }
  // The value of the texel holding texel-coordinate point (x, y); `outside` off the texture.
  double At(double x, double y, double outside) const;
  // Mean value over the box [x0, x1] x [y0, y1] (texel coordinates, x0 <= x1, y0 <= y1);
  // the part of the box off the texture counts as `outside`. A box of zero area gives At().
  double BoxMean(double x0, double y0, double x1, double y1, double outside) const;
  // The texel values, row-major (width * height).
  const std::vector<float>& values() const { return values_; }

 private:
  // Integral of the texture over [-0.5, x] x [-0.5, y], x, y clamped to the texture.
  double Integral(double x, double y) const;

  int width_ = 0;
  int height_ = 0;
  std::vector<float> values_;
  std::vector<double> sat_;  // (width + 1) x (height + 1): sum of texels left of and above
};

// Reads a grey or black-and-white PNG (1, 2, 4, 8 or 16 bits, palette-free grey with or
// without alpha; alpha is refused unless every pixel is opaque) into a texture. Colour PNGs
// and other formats are refused: a printed marker's grey is what the file says, not a
// conversion of our choosing. Throws Error(file, key, what) naming `file` (the scene file that
// names the image) and `key` on a missing, unreadable, colour or oversized image; `path` is the
// image's path.
ImageTexture ReadGreyPngTexture(const std::string& path, const std::string& file,
                                const std::string& key,
                                const ImageLimits& limits = ImageLimits());

// A photograph (PNG or JPEG, grey or colour) as 8-bit grey, for the backgrounds and
// distractor planes of randomised scenes. Colour becomes luminance (libjpeg's
// JCS_GRAYSCALE; libpng's rgb_to_gray with the Rec. 709 weights), alpha is dropped, 16-bit
// keeps its high byte. Images larger than `max_side_px` on their longer side come out
// smaller: a JPEG decoded at 1/2, 1/4 or 1/8 (the largest of these that keeps the longer side
// at least max_side_px), then either format box-averaged by a whole factor down to at most
// 2 * max_side_px. `limits` is checked on the header before decoding. Throws
// Error(file, key, path + ": ...") on a missing, unreadable or oversized file.
ImageU8 ReadGreyPhoto(const std::string& path, const std::string& file, const std::string& key,
                      int max_side_px, const ImageLimits& limits = ImageLimits());

}  // namespace ringsim
