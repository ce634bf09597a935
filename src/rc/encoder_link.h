#pragma once
// The daemon's half of the PPM-encoder link: builds CONFIG / CHANNELS / STATUS_REQUEST packets
// and decodes the encoder's STATUS, with the codec both sides compile
// (firmware/ppm-encoder/ppm_link.h; protocol in docs/ppm-encoder-protocol.md). No I/O here:
// drivers/ppm moves the bytes, the simavr tests feed them straight into the firmware.
//
// Thread-bound to the PPM thread; nothing allocates after construction.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "config/ppm_config.h"
#include "firmware/ppm-encoder/ppm_link.h"
#include "rc/channel_frame.h"

namespace deckhand {

struct EncoderLinkStats {
  std::uint64_t configs_sent = 0;
  std::uint64_t channels_sent = 0;
  std::uint64_t status_received = 0;
  std::uint64_t bad_frames = 0;  // malformed / CRC-failed / unexpected messages from the encoder
  std::uint64_t clamped_values = 0;  // values outside the configured end points, clamped
  std::uint64_t count_mismatch = 0;  // frames with another channel count than configured
};

class EncoderLink {
 public:
  static constexpr std::size_t kMaxFrameBytes = PPMLINK_MAX_FRAME;
  using Packet = std::array<std::uint8_t, kMaxFrameBytes>;

  // The link configuration for a [ppm] section; nullopt with the reason when the encoder would
  // refuse it (the limits of ppmlink_validate_config).
  static std::optional<ppmlink_config> make_config(const PpmConfig& config, std::string* why);
  // Nearest 0.5 µs encoder tick.
  static std::uint16_t ns_to_ticks(std::int32_t width_ns) noexcept;

  // `config` must be valid (make_config or ppmlink_validate_config).
  explicit EncoderLink(const ppmlink_config& config) noexcept;

  // Each returns the framed bytes written into `out` (0 when the frame cannot be sent).
  std::size_t config_packet(Packet& out) noexcept;
  std::size_t channels_packet(const ChannelFrame& frame, Packet& out) noexcept;
  std::size_t status_request_packet(Packet& out) noexcept;

  // Feeds bytes read from the encoder; returns the number of STATUS messages decoded.
  int receive(std::span<const std::uint8_t> bytes) noexcept;

  // After a reconnection: the encoder may have reset, its last STATUS no longer holds.
  void forget_status() noexcept {
    has_status_ = false;
    ppmlink_decoder_reset(&decoder_);
  }
  bool has_status() const noexcept { return has_status_; }
  const ppmlink_status& status() const noexcept { return status_; }
  // The encoder reports our configuration as its own (after a reset it reports none).
  bool encoder_configured() const noexcept {
    return has_status_ && status_.state != PPMLINK_STATE_UNCONFIGURED &&
           status_.config_crc == config_crc_;
  }
  std::uint16_t config_crc() const noexcept { return config_crc_; }
  const ppmlink_config& config() const noexcept { return config_; }
  const EncoderLinkStats& stats() const noexcept { return stats_; }

 private:
  std::size_t frame(std::size_t message_len, Packet& out) noexcept;

  ppmlink_config config_;
  std::uint16_t config_crc_;
  std::uint8_t seq_ = 0;
  std::array<std::uint8_t, PPMLINK_MAX_MESSAGE> message_{};
  ppmlink_decoder decoder_{};
  ppmlink_status status_{};
  bool has_status_ = false;
  EncoderLinkStats stats_;
};

}  // namespace deckhand
