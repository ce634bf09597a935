#pragma once
// DroneCAN message transfers: splitting a payload into frames and reassembling frames into
// payloads. A payload of up to 7 bytes is one frame (no CRC); a longer one starts with the
// transfer CRC (little-endian, seeded with the data type signature) and spans frames of up to 7
// payload bytes plus the tail byte, toggling from 0.
//
// Both are fixed-size (no allocation). TransferEncoder is reentrant; TransferReceiver is
// thread-bound to the thread that reads the bus.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "dronecan/can_frame.h"
#include "dronecan/dronecan.h"

namespace deckhand::dronecan {

inline constexpr std::size_t kMaxPayloadBytes = 64;  // enough for the messages used here
inline constexpr std::size_t kMaxFramesPerTransfer = (kMaxPayloadBytes + 2 + 6) / 7;

// Frames for one message transfer; returns how many were written (0 if `out` is too small or
// the payload too long).
std::size_t encode_message_transfer(const MessageId& id, std::uint64_t signature,
                                    std::uint8_t transfer_id, std::span<const std::uint8_t> payload,
                                    std::span<CanFrame> out) noexcept;

struct Transfer {
  MessageId id;
  std::uint8_t transfer_id = 0;
  std::int64_t t_ns = 0;                  // receive time of the first frame
  std::span<const std::uint8_t> payload;  // valid until the next accept()
};

struct ReceiverStats {
  std::uint64_t frames = 0;
  std::uint64_t transfers = 0;
  std::uint64_t not_subscribed = 0;  // other types, service frames, standard IDs: ignored
  std::uint64_t bad_frame = 0;       // empty frame (no tail byte)
  std::uint64_t missed_start = 0;    // continuation without a transfer in progress
  std::uint64_t bad_toggle = 0;
  std::uint64_t bad_transfer_id = 0;
  std::uint64_t too_long = 0;
  std::uint64_t bad_crc = 0;
  std::uint64_t timed_out = 0;   // a transfer abandoned half-way
  std::uint64_t no_session = 0;  // more concurrent senders than session slots
};

class TransferReceiver {
 public:
  static constexpr std::size_t kSessions = 8;
  static constexpr std::int64_t kTransferTimeoutNs = 2'000'000'000;  // UAVCAN v0: 2 s

  // Subscribes to a message type (set-up time; up to 4 types).
  bool subscribe(std::uint16_t data_type_id, std::uint64_t signature) noexcept;
  // Feeds one frame; returns true when it completed a transfer (then `out` is filled).
  bool accept(const CanFrame& frame, Transfer& out) noexcept;
  const ReceiverStats& stats() const noexcept { return stats_; }

 private:
  struct Subscription {
    std::uint16_t type = 0;
    std::uint64_t signature = 0;
    bool used = false;
  };
  struct Session {
    bool active = false;
    std::uint16_t type = 0;
    std::uint8_t source = 0;
    std::uint8_t transfer_id = 0;
    bool toggle = false;
    std::int64_t t_start_ns = 0;
    std::int64_t t_last_ns = 0;
    std::uint16_t crc_expected = 0;
    std::uint16_t crc = 0;
    std::size_t len = 0;
    std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  };
  Session* session_for(std::uint16_t type, std::uint8_t source, std::int64_t now_ns) noexcept;

  std::array<Subscription, 4> subs_{};
  std::array<Session, kSessions> sessions_{};
  std::array<std::uint8_t, kMaxPayloadBytes> single_{};
  ReceiverStats stats_;
};

}  // namespace deckhand::dronecan
