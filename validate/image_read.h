// Reading grey frames (PNG or JPEG, 8 or 16 bit) with every check made before the decoder
// runs: the header's size against limits (and the camera), a cut file refused. Shared by
// `ringsim detect` and `ringsim validate`.
#pragma once

#include <string>

#include "core/image.h"
#include "core/image_header.h"

namespace ringsim {

// Reads `path` and checks it (ReadImageHeader, CheckImageBytes); throws Error(path, "", ...)
// when it is missing, not a PNG or JPEG, malformed, truncated or above `limits`.
ImageHeader CheckImageFile(const std::string& path, const ImageLimits& limits = {});

// Throws unless the image's header states `width` x `height` (the camera's size); `camera`
// names the camera file in the message.
void CheckImageSize(const ImageHeader& header, int width, int height, const std::string& path,
                    const std::string& camera);

// CheckImageFile, then decodes to 8-bit grey: colour by OpenCV's grey weights, 16-bit through
// Grey16To8. The sensor's own orientation: an EXIF rotation is not applied.
ImageU8 ReadGreyImageFile(const std::string& path, const ImageLimits& limits = {});

// The same from bytes in memory (for the fuzz harness); `name` names them in errors.
ImageU8 DecodeGreyImage(const std::string& bytes, const std::string& name, const ImageLimits& limits = {});

}  // namespace ringsim
