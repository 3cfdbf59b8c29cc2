#pragma once

#include <filesystem>

#include "pipeline/core/image.h"

namespace semexp::io {

namespace fs = std::filesystem;

// PNG reading with the checks every stage needs; errors name the file and what was expected
// (bit depth, channels, size). Colour images are RGB in memory (OpenCV's BGR stays inside).
ImageU8 ReadPngRgb(const fs::path& path);
ImageU8 ReadPngGray8(const fs::path& path);
ImageU16 ReadPngGray16(const fs::path& path);
// Exactly `channels` channels (1 or 3) of the given bit depth; channel 0 is the PNG's red.
ImageU8 ReadPng8(const fs::path& path, int channels);
ImageU16 ReadPng16(const fs::path& path, int channels);

// Deterministic PNG writing (same pixels → same bytes). Parent directories must exist.
void WritePng(const fs::path& path, const ImageU8& image);   // 1 (gray) or 3 (RGB) channels
void WritePng(const fs::path& path, const ImageU16& image);  // 1 or 3 channels

}  // namespace semexp::io
