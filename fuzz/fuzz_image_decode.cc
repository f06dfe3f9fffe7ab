// Image decoding (validate/image_read.cc: header checks, then OpenCV's PNG/JPEG decoders).
#include "fuzz/fuzz_util.h"
#include "validate/image_read.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  // Small limits: the fuzzer explores headers, not 268 Mpx allocations.
  ringsim::ImageLimits limits;
  limits.max_pixels = 1 << 22;
  limits.max_side_px = 4096;
  ringsim::fuzz::ExpectOnlyErrors([&] { ringsim::DecodeGreyImage(bytes, "input", limits); });
  return 0;
}
