#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace semexp {

// A plain row-major image with interleaved channels. Our headers use this instead of cv::Mat so
// that OpenCV stays inside the few .cc files that read and write images.
template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::vector<T> data;

  Image() = default;
  Image(int w, int h, int c = 1, T fill = T{})
      : width(w), height(h), channels(c), data(static_cast<size_t>(w) * h * c, fill) {}

  T& at(int x, int y, int c = 0) { return data[Index(x, y, c)]; }
  const T& at(int x, int y, int c = 0) const { return data[Index(x, y, c)]; }
  bool empty() const { return data.empty(); }
  bool SameSize(int w, int h) const { return width == w && height == h; }

 private:
  size_t Index(int x, int y, int c) const {
    return (static_cast<size_t>(y) * width + x) * channels + c;
  }
};

using ImageU8 = Image<uint8_t>;
using ImageU16 = Image<uint16_t>;
using ImageF32 = Image<float>;

}  // namespace semexp
