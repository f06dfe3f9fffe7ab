// Writing images: PNG (8 or 16 bit grey, with metadata text chunks) and OpenEXR.
// Every writer goes through a temporary file and rename, so no half-written file is left.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/image.h"

namespace ringsim {

// Key/value text stored in the PNG (tEXt chunks), e.g. {"ringsim.camera": "<json>"}.
using ImageMetadata = std::map<std::string, std::string>;

void WritePng8(const std::string& path, const ImageU8& image, const ImageMetadata& metadata = {});
void WritePng16(const std::string& path, const ImageU16& image, const ImageMetadata& metadata = {});
// `dpi` > 0 is written as the pHYs chunk so printers keep the physical size.
void WritePng8WithDpi(const std::string& path, const ImageU8& image, double dpi);

// One named float channel of an EXR file ("Y", "Z", "marker_id", "u", "v", ...).
struct ExrChannel {
  std::string name;
  const ImageF* image = nullptr;  // all channels share one size
};
void WriteExr(const std::string& path, const std::vector<ExrChannel>& channels,
              const ImageMetadata& metadata = {});

}  // namespace ringsim

namespace ringsim {

// Reads one float channel of an EXR file written by WriteExr (for tests and tools).
// Throws Error(path, name, ...) when the file or the channel is missing.
ImageF ReadExrChannel(const std::string& path, const std::string& name);
// The string attributes of an EXR file's header.
ImageMetadata ReadExrMetadata(const std::string& path);

}  // namespace ringsim
