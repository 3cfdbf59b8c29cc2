#include "pipeline/io/image_io.h"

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

void WriteMat(const fs::path& path, const cv::Mat& mat) {
  // Fixed compression level: identical pixels give identical files.
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 1};
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), mat, params);
  } catch (const cv::Exception& e) {
    throw Error(path.string(), "", std::string("PNG write failed: ") + e.what());
  }
  if (!ok) throw Error(path.string(), "", "PNG write failed (disk full or not writable?)");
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

// 1 or 3 channels; channel 0 goes to the PNG's red (OpenCV writes BGR).
template <typename T>
void WriteImage(const fs::path& path, const Image<T>& image, int cv_depth, const char* bits) {
  if (image.channels != 1 && image.channels != 3) {
    throw Error(path.string(), "channels",
                std::string("can only write 1 or 3 channel ") + bits + " PNGs");
  }
  const cv::Mat mat(image.height, image.width, CV_MAKETYPE(cv_depth, image.channels),
                    const_cast<T*>(image.data.data()));
  if (image.channels == 1) {
    WriteMat(path, mat);
    return;
  }
  cv::Mat bgr;
  cv::cvtColor(mat, bgr, cv::COLOR_RGB2BGR);
  WriteMat(path, bgr);
}

}  // namespace

void WritePng(const fs::path& path, const ImageU8& image) {
  WriteImage(path, image, CV_8U, "8-bit");
}

void WritePng(const fs::path& path, const ImageU16& image) {
  WriteImage(path, image, CV_16U, "16-bit");
}

}  // namespace semexp::io
