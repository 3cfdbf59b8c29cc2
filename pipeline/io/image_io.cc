#include "pipeline/io/image_io.h"

#include <png.h>

#include <bit>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"

namespace semexp::io {
namespace {

const char* DepthName(int depth) {
  switch (depth) {
    case CV_8U:
      return "8-bit";
    case CV_16U:
      return "16-bit";
    default:
      return "non-integer";
  }
}

// Whether a file with the PNG signature holds whole chunks up to IEND. libpng prints its own
// "libpng error" line on stderr for a truncated file; refusing it first keeps errors one line.
bool PngChunksComplete(const std::string& bytes) {
  static constexpr char kSignature[] = "\x89PNG\r\n\x1a\n";
  if (bytes.compare(0, 8, kSignature, 8) != 0) return true;  // not PNG: leave it to the decoder
  size_t pos = 8;
  while (pos + 12 <= bytes.size()) {
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + pos);
    const size_t length = (size_t{p[0]} << 24) | (size_t{p[1]} << 16) | (size_t{p[2]} << 8) | p[3];
    if (length > bytes.size() - pos - 12) return false;
    if (bytes.compare(pos + 4, 4, "IEND") == 0) return true;
    pos += 12 + length;
  }
  return false;
}

cv::Mat ReadImage(const fs::path& path) {
  if (!fs::exists(path)) throw Error(path.string(), "", "file not found");
  const std::string bytes = ReadFile(path);
  if (bytes.empty() || !PngChunksComplete(bytes)) {
    throw Error(path.string(), "", "not a readable PNG (truncated or corrupt)");
  }
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
  cv::Mat mat = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  if (mat.empty()) throw Error(path.string(), "", "not a readable PNG (truncated or corrupt)");
  return mat;
}

cv::Mat ReadChecked(const fs::path& path, int want_depth, int want_channels) {
  const cv::Mat mat = ReadImage(path);
  if (mat.depth() != want_depth) {
    throw Error(
        path.string(), "bit depth",
        std::string("expected a ") + DepthName(want_depth) + " PNG, got " + DepthName(mat.depth()));
  }
  if (mat.channels() != want_channels) {
    throw Error(path.string(), "channels",
                "expected " + std::to_string(want_channels) + " channel(s), got " +
                    std::to_string(mat.channels()));
  }
  return mat;
}

template <typename T>
Image<T> FromMat(cv::Mat mat) {
  // Channel 0 is the PNG's red in memory; OpenCV keeps BGR order.
  if (mat.channels() == 3) cv::cvtColor(mat, mat, cv::COLOR_BGR2RGB);
  Image<T> image(mat.cols, mat.rows, mat.channels());
  for (int y = 0; y < mat.rows; ++y) {
    std::memcpy(&image.at(0, y), mat.ptr(y), sizeof(T) * mat.cols * mat.channels());
  }
  return image;
}

}  // namespace

ImageU8 ReadPngRgb(const fs::path& path) {
  cv::Mat mat = ReadImage(path);
  if (mat.depth() != CV_8U) throw Error(path.string(), "bit depth", "expected an 8-bit colour PNG");
  if (mat.channels() == 4)
    cv::cvtColor(mat, mat, cv::COLOR_BGRA2BGR);
  else if (mat.channels() == 1)
    cv::cvtColor(mat, mat, cv::COLOR_GRAY2BGR);
  return FromMat<uint8_t>(mat);
}

ImageU8 ReadPngGray8(const fs::path& path) { return FromMat<uint8_t>(ReadChecked(path, CV_8U, 1)); }

ImageU16 ReadPngGray16(const fs::path& path) {
  return FromMat<uint16_t>(ReadChecked(path, CV_16U, 1));
}

ImageU8 ReadPng8(const fs::path& path, int channels) {
  return FromMat<uint8_t>(ReadChecked(path, CV_8U, channels));
}

ImageU16 ReadPng16(const fs::path& path, int channels) {
  return FromMat<uint16_t>(ReadChecked(path, CV_16U, channels));
}

namespace {

void AppendToString(png_structp png, png_bytep data, png_size_t size) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), size);
}
void NoFlush(png_structp /*png*/) {}
void NoWarning(png_structp /*png*/, png_const_charp /*message*/) {}

// PNG of `height` rows of `width` × `channels` samples of `bits` (8 or 16, host byte order),
// channel 0 first (gray, or red of RGB). Filter Up and zlib level 1, fixed, so the same pixels
// give the same bytes. Measured on a flight's and its segmentation's images against libpng's
// adaptive filters at level 1 (what OpenCV's imwrite does with a compression level): 1.5-4x faster
// and 7-20 % smaller (smooth 16-bit confidences compress best against the row above).
// libpng reports errors by longjmp: nothing with a destructor is created after the setjmp.
bool EncodePng(const uint8_t* pixels, int width, int height, int channels, int bits,
               std::string& out) {
  const size_t row_bytes = static_cast<size_t>(width) * channels * (bits / 8);
  out.clear();
  // Room for stored deflate blocks of incompressible rows: the append callback never reallocates.
  out.reserve(row_bytes * height + static_cast<size_t>(height) * 8 + (row_bytes * height) / 1000 +
              1024);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, NoWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png)) != 0) {
    png_destroy_write_struct(&png, info == nullptr ? nullptr : &info);
    return false;
  }
  png_set_write_fn(png, &out, AppendToString, NoFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), bits,
               channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
  png_set_compression_level(png, 1);
  png_write_info(png, info);
  if (bits == 16 && std::endian::native == std::endian::little) png_set_swap(png);
  for (int y = 0; y < height; ++y) {
    // libpng's row pointer is not const, but it only reads the row.
    png_write_row(png, const_cast<png_bytep>(pixels + row_bytes * y));
  }
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

template <typename T>
void WriteImage(const fs::path& path, const Image<T>& image, const char* bits) {
  if (image.channels != 1 && image.channels != 3) {
    throw Error(path.string(), "channels",
                std::string("can only write 1 or 3 channel ") + bits + " PNGs");
  }
  if (image.width <= 0 || image.height <= 0) {
    throw Error(path.string(), "size", "cannot write an empty image as PNG");
  }
  thread_local std::string bytes;  // frame-sized: reused rather than reallocated per image
  if (!EncodePng(reinterpret_cast<const uint8_t*>(image.data.data()), image.width, image.height,
                 image.channels, static_cast<int>(8 * sizeof(T)), bytes)) {
    throw Error(path.string(), "", "PNG encoding failed");
  }
  // The stages write images into a staging directory that is published whole, so a plain write
  // suffices (no per-file rename or fsync).
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    throw Error(path.string(), "", std::string("cannot create: ") + std::strerror(errno));
  }
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
  const int saved = errno;
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed) {
    std::remove(path.c_str());
    throw Error(path.string(), "",
                std::string("PNG write failed: ") + std::strerror(written ? errno : saved));
  }
}

}  // namespace

void WritePng(const fs::path& path, const ImageU8& image) { WriteImage(path, image, "8-bit"); }

void WritePng(const fs::path& path, const ImageU16& image) { WriteImage(path, image, "16-bit"); }

}  // namespace semexp::io
