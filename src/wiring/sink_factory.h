#pragma once
// Builds the hardware stage adapters (wiring/sinks.h) behind the pipeline's interfaces. Kept
// apart from sinks.h so that code seeing the pipeline does not also pull in drivers/ppm.
// Start-up only; free functions, reentrant.
#include <memory>
#include <string>

#include "config/daemon_config.h"
#include "geometry/camera_file.h"
#include "geometry/depth_camera.h"
#include "pipeline/stages.h"

namespace deckhand::wiring {

// The [ppm] emitter driven through PpmSender; nullptr with `error` naming the device.
std::unique_ptr<pipeline::CommandSink> make_ppm_sink(const PpmConfig& config, std::string* error);
// The [camera] V4L2 device at the camera file's size and format; throws std::runtime_error.
std::unique_ptr<pipeline::FrameSource> make_camera_source(const DaemonConfig& config,
                                                          const CameraFile& camera);
// The [imu] serial IMU (reconnecting reader).
std::unique_ptr<pipeline::ImuSource> make_imu_source(const imu::ImuConfig& config);
// [pilot]: the pilot's SBUS receiver (opens lazily and reconnects: never throws).
std::unique_ptr<pipeline::PilotSource> make_pilot_source(const flight::PilotConfig& config);
// [can]: the DroneCAN rangefinder link; throws std::runtime_error naming the interface.
std::unique_ptr<pipeline::RangeSource> make_range_source(const dronecan::CanConfig& config);
// The range camera of [depth]: V4L2 capture of the depth camera file's Y16/Z16 frames.
std::unique_ptr<pipeline::FrameSource> make_depth_source(const CameraConfig& config,
                                                         const DepthCamera& camera);

}  // namespace deckhand::wiring
