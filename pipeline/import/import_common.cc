#include "pipeline/import/import_common.h"

#include <array>
#include <fstream>

#include "pipeline/app/record_frames.h"
#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/io/image_io.h"
#include "pipeline/io/run_layout.h"

namespace semexp::import {
namespace {

// Bit depth and colour type from the IHDR chunk, which the PNG standard puts first.
bool PngFormat(const fs::path& path, int bit_depth, int color_type) {
  std::ifstream in(path, std::ios::binary);
  std::array<unsigned char, 26> head{};
  if (!in.read(reinterpret_cast<char*>(head.data()), head.size())) return false;
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  for (int i = 0; i < 8; ++i) {
    if (head[i] != kSignature[i]) return false;
  }
  return head[12] == 'I' && head[13] == 'H' && head[14] == 'D' && head[15] == 'R' &&
         head[24] == bit_depth && head[25] == color_type;
}

template <typename Image>
void RequireSize(const Image& image, const PinholeCamera& camera, const fs::path& path) {
  Require(image.SameSize(camera.width, camera.height), path.string(), "size",
          "expected " + std::to_string(camera.width) + "×" + std::to_string(camera.height) +
              " (the camera's), got " + std::to_string(image.width) + "×" +
              std::to_string(image.height));
}

}  // namespace

bool IsPng8Rgb(const fs::path& path) { return PngFormat(path, 8, 2); }
bool IsPng16Gray(const fs::path& path) { return PngFormat(path, 16, 0); }

FlightImport::FlightImport(app::StageContext& ctx, const PinholeCamera& camera)
    : ctx_(ctx),
      camera_(camera),
      staging_(io::RunLayout(ctx.run_dir).flight()),
      writer_(staging_.path(), [&] {
        io::Flight header;
        header.camera = camera;
        return header;
      }()) {}

void FlightImport::AddFrame(const io::FlightFrame& frame, const fs::path& rgb_src,
                            const fs::path& depth_src) {
  // Decoding validates every file, also the ones copied as they are (a truncated PNG can have
  // a perfect header).
  const ImageU8 rgb = io::ReadPngRgb(rgb_src);  // converts gray, palette and RGBA to RGB
  RequireSize(rgb, camera_, rgb_src);
  const ImageU16 depth = io::ReadPngGray16(depth_src);  // 8-bit depth has no metric meaning
  RequireSize(depth, camera_, depth_src);

  // The writer owns the listings and flight.yaml; source files already in the flight's pixel
  // format then replace what it encoded, so imported images are the recorded bytes.
  writer_.AddFrame(frame, rgb, depth, nullptr, nullptr);
  const fs::path rgb_dst = staging_.path() / "rgb" / (frame.timestamp + ".png");
  const fs::path depth_dst = staging_.path() / "depth" / (frame.timestamp + ".png");
  if (IsPng8Rgb(rgb_src)) fs::copy_file(rgb_src, rgb_dst, fs::copy_options::overwrite_existing);
  if (IsPng16Gray(depth_src)) {
    fs::copy_file(depth_src, depth_dst, fs::copy_options::overwrite_existing);
  }
  ctx_.run->AddArtifact(db::Role::kIn, rgb_src);
  ctx_.run->AddArtifact(db::Role::kIn, depth_src);
  ++frames_;
}

void FlightImport::Commit() {
  Require(frames_ > 0, ctx_.run_dir.string(), "frames", "no frame to import");
  writer_.Finish();
  io::ReadFlight(staging_.path());  // what every later stage will check, before publishing
  staging_.Commit();
  const fs::path flight_dir = io::RunLayout(ctx_.run_dir).flight();
  app::RecordFrames(*ctx_.db, ctx_.run->id(), io::ReadFlight(flight_dir));
  ctx_.run->AddOutputsUnder(flight_dir);
  ctx_.Log("wrote " + std::to_string(frames_) + " frames to " + flight_dir.string());
}

}  // namespace semexp::import
