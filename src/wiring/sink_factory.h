#pragma once
// Builds the hardware stage adapters (wiring/sinks.h) behind the pipeline's interfaces. Kept
// apart from sinks.h so that code seeing the pipeline does not also pull in drivers/ppm.
// Start-up only; free functions, reentrant.
#include <memory>
#include <string>

#include "config/daemon_config.h"
#include "geometry/camera_file.h"
#include "pipeline/stages.h"

namespace deckhand::wiring {

// The [ppm] emitter driven through PpmSender; nullptr with `error` naming the device.
std::unique_ptr<pipeline::CommandSink> make_ppm_sink(const PpmConfig& config, std::string* error);
// The [camera] V4L2 device at the camera file's size and format; throws std::runtime_error.
std::unique_ptr<pipeline::FrameSource> make_camera_source(const DaemonConfig& config,
                                                          const CameraFile& camera);
// The [imu] serial IMU (reconnecting reader).
std::unique_ptr<pipeline::ImuSource> make_imu_source(const imu::ImuConfig& config);

}  // namespace deckhand::wiring
