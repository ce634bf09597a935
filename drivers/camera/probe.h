#pragma once
// What a V4L2 device offers: identity, capabilities, inputs, formats with their sizes and frame
// rates, and controls. For `deckhand camera probe` and for messages; allocates freely (never on
// the capture path). Reentrant.
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/camera/capture_types.h"
#include "drivers/camera/v4l2_io.h"

namespace deckhand::camera {

struct ProbedFormat {
  std::uint32_t fourcc = 0;
  std::string description;
  bool usable = false;             // one deckhand reads (GREY, YUYV, RGB24)
  std::vector<std::string> sizes;  // "640x480 (30, 15 fps)" or "16..16384 step 2 x ..."
};

struct ProbedControl {
  std::uint32_t id = 0;
  std::string name;
  std::int64_t minimum = 0;
  std::int64_t maximum = 0;
  std::int64_t value = 0;
  bool inactive = false;
};

struct DeviceDescription {
  std::string path;  // as given
  std::string node;  // links resolved
  std::string driver;
  std::string card;
  std::string bus_info;
  std::uint32_t device_caps = 0;
  bool capture = false;  // single-planar capture with streaming I/O: what V4l2Camera needs
  std::vector<std::string> inputs;
  int current_input = -1;
  std::vector<ProbedFormat> formats;
  std::vector<ProbedControl> controls;
};

CameraStatus probe_device(const std::string& path, DeviceDescription& description,
                          V4l2Io& io = kernel_v4l2_io());
// Multi-line report of a probe.
std::string format_report(const DeviceDescription& d);

}  // namespace deckhand::camera
