#include "dronecan/transfer.h"

#include <algorithm>

namespace deckhand::dronecan {

std::size_t encode_message_transfer(const MessageId& id, std::uint64_t signature,
                                    std::uint8_t transfer_id, std::span<const std::uint8_t> payload,
                                    std::span<CanFrame> out) noexcept {
  const std::uint32_t can_id = encode_message_id(id);
  if (payload.size() <= 7) {
    if (out.empty()) {
      return 0;
    }
    CanFrame& f = out[0];
    f = CanFrame{};
    f.id = can_id;
    std::copy(payload.begin(), payload.end(), f.data.begin());
    f.data[payload.size()] = encode_tail({true, true, false, transfer_id});
    f.len = static_cast<std::uint8_t>(payload.size() + 1);
    return 1;
  }
  if (payload.size() > kMaxPayloadBytes) {
    return 0;
  }
  const std::uint16_t crc = crc16_add(transfer_crc_seed(signature), payload);
  std::array<std::uint8_t, kMaxPayloadBytes + 2> stream{};
  stream[0] = static_cast<std::uint8_t>(crc);
  stream[1] = static_cast<std::uint8_t>(crc >> 8);
  std::copy(payload.begin(), payload.end(), stream.begin() + 2);
  const std::size_t total = payload.size() + 2;
  const std::size_t frames = (total + 6) / 7;
  if (out.size() < frames) {
    return 0;
  }
  bool toggle = false;
  for (std::size_t k = 0; k < frames; ++k) {
    CanFrame& f = out[k];
    f = CanFrame{};
    f.id = can_id;
    const std::size_t pos = 7 * k;
    const std::size_t n = std::min<std::size_t>(7, total - pos);
    std::copy_n(stream.begin() + static_cast<std::ptrdiff_t>(pos), n, f.data.begin());
    f.data[n] = encode_tail({k == 0, k + 1 == frames, toggle, transfer_id});
    f.len = static_cast<std::uint8_t>(n + 1);
    toggle = !toggle;
  }
  return frames;
}

bool TransferReceiver::subscribe(std::uint16_t data_type_id, std::uint64_t signature) noexcept {
  for (Subscription& s : subs_) {
    if (!s.used) {
      s = {data_type_id, signature, true};
      return true;
    }
  }
  return false;
}

TransferReceiver::Session* TransferReceiver::session_for(std::uint16_t type, std::uint8_t source,
                                                         std::int64_t now_ns) noexcept {
  Session* free_slot = nullptr;
  for (Session& s : sessions_) {
    if (s.active && s.type == type && s.source == source) {
      return &s;
    }
    if (s.active && now_ns - s.t_last_ns > kTransferTimeoutNs) {
      s.active = false;
      ++stats_.timed_out;
    }
    if (!s.active && free_slot == nullptr) {
      free_slot = &s;
    }
  }
  return free_slot;
}

bool TransferReceiver::accept(const CanFrame& frame, Transfer& out) noexcept {
  ++stats_.frames;
  if (!frame.extended || is_service_frame(frame.id)) {
    ++stats_.not_subscribed;
    return false;
  }
  const MessageId id = decode_message_id(frame.id);
  const Subscription* sub = nullptr;
  for (const Subscription& s : subs_) {
    if (s.used && s.type == id.data_type_id) {
      sub = &s;
    }
  }
  if (sub == nullptr) {
    ++stats_.not_subscribed;
    return false;
  }
  if (frame.len == 0 || frame.len > 8) {
    ++stats_.bad_frame;
    return false;
  }
  const Tail tail = decode_tail(frame.data[frame.len - 1u]);
  const std::span<const std::uint8_t> data(frame.data.data(), frame.len - 1u);

  if (tail.start && tail.end) {
    if (tail.toggle) {
      ++stats_.bad_toggle;
      return false;
    }
    std::copy(data.begin(), data.end(), single_.begin());
    out = {id, tail.transfer_id, frame.t_ns, std::span(single_.data(), data.size())};
    ++stats_.transfers;
    return true;
  }
  Session* s = session_for(id.data_type_id, id.source_node_id, frame.t_ns);
  if (s == nullptr) {
    ++stats_.no_session;
    return false;
  }
  if (tail.start) {
    // A new start abandons whatever this sender left unfinished.
    if (s->active) {
      ++stats_.timed_out;
    }
    if (tail.toggle || data.size() < 2) {
      ++stats_.bad_toggle;
      s->active = false;
      return false;
    }
    s->active = true;
    s->type = id.data_type_id;
    s->source = id.source_node_id;
    s->transfer_id = tail.transfer_id;
    s->toggle = true;  // the next frame's toggle
    s->t_start_ns = frame.t_ns;
    s->t_last_ns = frame.t_ns;
    s->crc_expected = static_cast<std::uint16_t>(data[0] | (data[1] << 8));
    s->crc = crc16_add(transfer_crc_seed(sub->signature), data.subspan(2));
    s->len = data.size() - 2;
    std::copy(data.begin() + 2, data.end(), s->buf.begin());
    return false;
  }
  if (!s->active) {
    ++stats_.missed_start;
    return false;
  }
  if (tail.transfer_id != s->transfer_id) {
    ++stats_.bad_transfer_id;
    s->active = false;
    return false;
  }
  if (tail.toggle != s->toggle) {
    ++stats_.bad_toggle;
    s->active = false;
    return false;
  }
  if (s->len + data.size() > s->buf.size()) {
    ++stats_.too_long;
    s->active = false;
    return false;
  }
  std::copy(data.begin(), data.end(), s->buf.begin() + static_cast<std::ptrdiff_t>(s->len));
  s->len += data.size();
  s->crc = crc16_add(s->crc, data);
  s->toggle = !s->toggle;
  s->t_last_ns = frame.t_ns;
  if (!tail.end) {
    return false;
  }
  s->active = false;
  if (s->crc != s->crc_expected) {
    ++stats_.bad_crc;
    return false;
  }
  out = {id, s->transfer_id, s->t_start_ns, std::span(s->buf.data(), s->len)};
  ++stats_.transfers;
  return true;
}

}  // namespace deckhand::dronecan
