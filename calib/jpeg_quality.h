// The IJG quality a JPEG file was written at, read from its luminance quantisation table.
//
// libjpeg (and every encoder built on it: cameras' firmware, OpenCV, PIL, ImageMagick)
// scales the standard table of ITU-T T.81 Annex K.1 by quality q in [1, 100]:
//   s = q < 50 ? 5000 / q : 200 - 2 q,   Q[i] = clamp((K[i] s + 50) / 100, 1, 255)
// (jcparam.c, jpeg_quality_scaling / jpeg_add_quant_table). The estimate is the q whose
// scaled table is nearest to the file's (sum of absolute differences); an encoder with its own
// tables gets the nearest q and a non-zero `table_error`.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ringsim {

struct JpegQualityEstimate {
  int quality = 0;         // IJG quality, [1, 100]
  double table_error = 0;  // mean |file table - scaled standard table| over the 64 entries
};

// nullopt when the bytes are not a JPEG or carry no luminance (id 0) table.
std::optional<JpegQualityEstimate> JpegQualityFromBytes(const std::vector<uint8_t>& bytes);
// Reads the file; nullopt when it is not a JPEG. Throws Error(path, "", ...) when unreadable.
std::optional<JpegQualityEstimate> JpegQualityFromFile(const std::string& path);

// The IJG luminance table at quality q, in natural (row-major) order.
std::vector<int> IjgLuminanceTable(int quality);

}  // namespace ringsim
