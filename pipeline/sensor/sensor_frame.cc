#include "pipeline/sensor/sensor_frame.h"

#include "pipeline/render/renderer.h"

namespace semexp::sensor {

SensorFrame EncodeView(const render::RenderedView& view, const PinholeCamera& camera) {
  SensorFrame out;
  out.rgb = view.rgb;
  out.depth = ImageU16(camera.width, camera.height);
  out.labels = ImageU8(camera.width, camera.height);
  out.instances = ImageU16(camera.width, camera.height);
  for (size_t p = 0; p < out.depth.data.size(); ++p) {
    const uint16_t d = EncodeDepth(view.depth.data[p], camera.depth_scale);
    out.depth.data[p] = d;
    out.labels.data[p] = d == 0 ? 0 : static_cast<uint8_t>(view.labels.data[p]);
    out.instances.data[p] = d == 0 ? 0 : view.instances.data[p];
  }
  return out;
}

}  // namespace semexp::sensor
