/*
 * ppm_link.h — the daemon ↔ PPM-encoder serial protocol (docs/ppm-encoder-protocol.md).
 *
 * One header compiled by both sides: avr-gcc (C99) for the ATmega328P firmware and g++ (C++20)
 * for the daemon's driver, so the two cannot drift. Everything is static inline, allocation-free
 * and reentrant; nothing depends on the host's endianness (fields are assembled byte by byte,
 * little-endian on the wire).
 *
 * Framing: each message is COBS-encoded and sent between 0x00 delimiters, so a receiver
 * re-synchronises on the next 0x00 after any garbage. A decoded message is
 *   type (1) | seq (1) | payload (type-specific) | CRC-16/CCITT-FALSE (2, LE) over type..payload
 */
#ifndef DECKHAND_PPM_LINK_H
#define DECKHAND_PPM_LINK_H

#include <stddef.h>
#include <stdint.h>

#define PPMLINK_VERSION 1u
#define PPMLINK_MAX_CHANNELS 16u
/* Timer1 at F_CPU/8 = 2 MHz: one tick is 0.5 µs. All times on the wire are in ticks. */
#define PPMLINK_TICKS_PER_US 2u
#define PPMLINK_BAUD 115200ul

/* Message types. Daemon → encoder below 0x80, encoder → daemon from 0x80. */
#define PPMLINK_MSG_CHANNELS 0x10u
#define PPMLINK_MSG_CONFIG 0x11u
#define PPMLINK_MSG_STATUS_REQUEST 0x12u
#define PPMLINK_MSG_STATUS 0x80u

/* CONFIG flags. IDLE_HIGH: the line idles high and pulses go low (else the reverse).
 * FAILSAFE_STOP: on timeout stop the train (else send the failsafe values). */
#define PPMLINK_FLAG_IDLE_HIGH 0x01u
#define PPMLINK_FLAG_FAILSAFE_STOP 0x02u
#define PPMLINK_FLAGS_KNOWN 0x03u

/* Limits every accepted CONFIG satisfies (ppmlink_validate_config). */
#define PPMLINK_MIN_SEPARATOR_TICKS 200u  /* 100 µs */
#define PPMLINK_MAX_SEPARATOR_TICKS 2000u /* 1000 µs */
#define PPMLINK_MIN_PULSE_TICKS 1000u     /* 500 µs: shortest slot accepted */
#define PPMLINK_MAX_PULSE_TICKS 5000u     /* 2500 µs: longest slot accepted */
#define PPMLINK_MIN_SYNC_TICKS 6000u      /* 3 ms: receivers find the frame start by this gap */
#define PPMLINK_MIN_TIMEOUT_MS 20u
#define PPMLINK_MAX_TIMEOUT_MS 10000u

/* Sizes: decoded message = 2 header + payload + 2 CRC; framed = COBS (+1 per 254) + 2 zeros. */
#define PPMLINK_CHANNELS_PAYLOAD(n) (1u + 2u * (n))
#define PPMLINK_CONFIG_PAYLOAD(n) (17u + 2u * (n))
#define PPMLINK_STATUS_PAYLOAD 22u
#define PPMLINK_MAX_MESSAGE (4u + PPMLINK_CONFIG_PAYLOAD(PPMLINK_MAX_CHANNELS))
#define PPMLINK_MAX_FRAME (PPMLINK_MAX_MESSAGE + 1u + 2u)

/* Errors (ppmlink_status.last_error and parse results). 0 = none. */
#define PPMLINK_OK 0u
#define PPMLINK_ERR_CRC 1u            /* checksum mismatch */
#define PPMLINK_ERR_FRAMING 2u        /* bad COBS, overlong frame, message too short */
#define PPMLINK_ERR_TYPE 3u           /* unknown message type */
#define PPMLINK_ERR_LENGTH 4u         /* payload length does not match the type / channel count */
#define PPMLINK_ERR_RANGE 5u          /* a value outside the accepted limits */
#define PPMLINK_ERR_NOT_CONFIGURED 6u /* CHANNELS before any CONFIG */
#define PPMLINK_ERR_DUPLICATE 7u      /* same sequence number as the previous message */
#define PPMLINK_ERR_COUNT 8u          /* channel count differs from the configured one */

/* Encoder state (ppmlink_status.state). */
#define PPMLINK_STATE_UNCONFIGURED 0u  /* after reset: train stopped, waiting for CONFIG */
#define PPMLINK_STATE_WAITING 1u       /* configured, no CHANNELS yet: train stopped */
#define PPMLINK_STATE_RUNNING 2u       /* sending the daemon's values */
#define PPMLINK_STATE_FAILSAFE_HOLD 3u /* timed out: sending the failsafe values */
#define PPMLINK_STATE_FAILSAFE_STOP 4u /* timed out: train stopped, line idle */

struct ppmlink_config {
  uint8_t channel_count;
  uint8_t flags;
  uint16_t frame_period_ticks;
  uint16_t separator_ticks;
  uint16_t min_pulse_ticks; /* CHANNELS values outside [min, max] are rejected */
  uint16_t max_pulse_ticks;
  uint16_t failsafe_timeout_ms;
  uint8_t status_every_frames; /* unsolicited STATUS every N frames; 0 = only on request */
  uint8_t reserved[4];         /* zero; room for later fields without a version bump */
  uint16_t failsafe_ticks[PPMLINK_MAX_CHANNELS];
};

struct ppmlink_status {
  uint8_t version;
  uint8_t state;
  uint8_t last_error;
  uint8_t last_seq;    /* sequence number of the last accepted message */
  uint8_t reset_cause; /* MCUSR at boot: 1 power-on, 2 external, 4 brown-out, 8 watchdog */
  uint8_t channel_count;
  uint32_t frames_sent;     /* frames put on the wire (failsafe-hold frames included) */
  uint16_t bad_packets;     /* framing and CRC errors */
  uint16_t rejected;        /* well-formed but refused (range, duplicate, count, order) */
  uint16_t lost;            /* gaps in the daemon's sequence numbers */
  uint16_t failsafe_events; /* entries into failsafe */
  uint16_t config_crc;      /* CRC-16 of the accepted CONFIG payload; 0 when unconfigured */
  uint16_t rx_overruns;     /* bytes dropped because the receive buffer was full */
};

/* ---- CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection; check("123456789") 0x29B1.
 * Bitwise, no table: 2 KiB of RAM on the AVR is worth more than the speed. */
static inline uint16_t ppmlink_crc16_update(uint16_t crc, uint8_t byte) {
  uint8_t bit;
  crc = (uint16_t)(crc ^ (uint16_t)((uint16_t)byte << 8));
  for (bit = 0; bit < 8u; ++bit) {
    crc = (crc & 0x8000u) ? (uint16_t)((uint16_t)(crc << 1) ^ 0x1021u) : (uint16_t)(crc << 1);
  }
  return crc;
}
static inline uint16_t ppmlink_crc16(const uint8_t* data, size_t len) {
  uint16_t crc = 0xFFFFu;
  size_t i;
  for (i = 0; i < len; ++i) {
    crc = ppmlink_crc16_update(crc, data[i]);
  }
  return crc;
}

static inline void ppmlink_put_u16(uint8_t* p, uint16_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)(v >> 8);
}
static inline uint16_t ppmlink_get_u16(const uint8_t* p) {
  return (uint16_t)((uint16_t)p[0] | (uint16_t)((uint16_t)p[1] << 8));
}
static inline void ppmlink_put_u32(uint8_t* p, uint32_t v) {
  ppmlink_put_u16(p, (uint16_t)(v & 0xFFFFu));
  ppmlink_put_u16(p + 2, (uint16_t)(v >> 16));
}
static inline uint32_t ppmlink_get_u32(const uint8_t* p) {
  return (uint32_t)ppmlink_get_u16(p) | ((uint32_t)ppmlink_get_u16(p + 2) << 16);
}

/* ---- COBS. Encodes `len` bytes into `out` between a leading and a trailing 0x00 (the leading
 * one flushes whatever partial garbage the receiver holds). Returns the bytes written, or 0 when
 * `cap` is too small. */
static inline size_t ppmlink_frame(const uint8_t* msg, size_t len, uint8_t* out, size_t cap) {
  size_t o = 0, code_at, i;
  uint8_t code = 1;
  if (cap < len + len / 254u + 3u) {
    return 0;
  }
  out[o++] = 0;
  code_at = o++;
  for (i = 0; i < len; ++i) {
    if (msg[i] == 0) {
      out[code_at] = code;
      code = 1;
      code_at = o++;
    } else {
      out[o++] = msg[i];
      ++code;
      if (code == 0xFFu) {
        out[code_at] = code;
        code = 1;
        code_at = o++;
      }
    }
  }
  out[code_at] = code;
  out[o++] = 0;
  return o;
}

/* Streaming COBS decoder, one byte at a time (the firmware feeds it from its receive ring). */
struct ppmlink_decoder {
  uint8_t buf[PPMLINK_MAX_MESSAGE];
  uint8_t len;
  uint8_t block_left; /* data bytes left in the current COBS block */
  uint8_t block_code; /* code byte of the current block; 0 before the first */
  uint8_t error;      /* PPMLINK_ERR_FRAMING once the frame is known bad */
};

static inline void ppmlink_decoder_reset(struct ppmlink_decoder* d) {
  d->len = 0;
  d->block_left = 0;
  d->block_code = 0;
  d->error = 0;
}

/* Result of feeding one byte. */
#define PPMLINK_FEED_MORE 0u  /* inside a frame (or idle) */
#define PPMLINK_FEED_FRAME 1u /* a complete frame is in buf[0..len) */
#define PPMLINK_FEED_BAD 2u   /* a frame ended and was malformed or too long */

static inline uint8_t ppmlink_decoder_feed(struct ppmlink_decoder* d, uint8_t byte) {
  uint8_t result;
  if (byte == 0) {
    if (d->block_code == 0 && d->error == 0) {
      result = PPMLINK_FEED_MORE; /* empty frame between two delimiters: nothing to report */
    } else if (d->error != 0 || d->block_left != 0) {
      result = PPMLINK_FEED_BAD;
    } else {
      result = PPMLINK_FEED_FRAME;
    }
    if (result != PPMLINK_FEED_FRAME) {
      ppmlink_decoder_reset(d);
    } else {
      d->block_left = 0;
      d->block_code = 0;
    }
    return result;
  }
  if (d->error != 0) {
    return PPMLINK_FEED_MORE;
  }
  if (d->block_left == 0) {
    /* A code byte; the zero implied by the previous block (code < 0xFF) belongs to the data. */
    if (d->block_code != 0 && d->block_code != 0xFFu) {
      if (d->len >= sizeof d->buf) {
        d->error = PPMLINK_ERR_FRAMING;
        return PPMLINK_FEED_MORE;
      }
      d->buf[d->len++] = 0;
    }
    d->block_code = byte;
    d->block_left = (uint8_t)(byte - 1u);
    return PPMLINK_FEED_MORE;
  }
  if (d->len >= sizeof d->buf) {
    d->error = PPMLINK_ERR_FRAMING;
    return PPMLINK_FEED_MORE;
  }
  d->buf[d->len++] = byte;
  --d->block_left;
  return PPMLINK_FEED_MORE;
}
/* After PPMLINK_FEED_FRAME, call this before feeding the next byte. */
static inline void ppmlink_decoder_consumed(struct ppmlink_decoder* d) {
  ppmlink_decoder_reset(d);
}

/* ---- Messages. The builders write the decoded message (type, seq, payload, CRC) into `msg`
 * (at least PPMLINK_MAX_MESSAGE bytes) and return its length; pass it to ppmlink_frame. */
static inline size_t ppmlink_seal(uint8_t* msg, size_t len) {
  ppmlink_put_u16(msg + len, ppmlink_crc16(msg, len));
  return len + 2u;
}

static inline size_t ppmlink_build_channels(uint8_t seq, const uint16_t* ticks, uint8_t count,
                                            uint8_t* msg) {
  uint8_t i;
  msg[0] = PPMLINK_MSG_CHANNELS;
  msg[1] = seq;
  msg[2] = count;
  for (i = 0; i < count; ++i) {
    ppmlink_put_u16(msg + 3 + 2u * i, ticks[i]);
  }
  return ppmlink_seal(msg, 3u + 2u * count);
}

static inline void ppmlink_config_payload(const struct ppmlink_config* c, uint8_t* p) {
  uint8_t i;
  p[0] = c->channel_count;
  p[1] = c->flags;
  ppmlink_put_u16(p + 2, c->frame_period_ticks);
  ppmlink_put_u16(p + 4, c->separator_ticks);
  ppmlink_put_u16(p + 6, c->min_pulse_ticks);
  ppmlink_put_u16(p + 8, c->max_pulse_ticks);
  ppmlink_put_u16(p + 10, c->failsafe_timeout_ms);
  p[12] = c->status_every_frames;
  for (i = 0; i < 4u; ++i) {
    p[13 + i] = c->reserved[i];
  }
  for (i = 0; i < c->channel_count && i < PPMLINK_MAX_CHANNELS; ++i) {
    ppmlink_put_u16(p + 17 + 2u * i, c->failsafe_ticks[i]);
  }
}

static inline size_t ppmlink_build_config(uint8_t seq, const struct ppmlink_config* c,
                                          uint8_t* msg) {
  msg[0] = PPMLINK_MSG_CONFIG;
  msg[1] = seq;
  ppmlink_config_payload(c, msg + 2);
  return ppmlink_seal(msg, 2u + PPMLINK_CONFIG_PAYLOAD(c->channel_count));
}

static inline size_t ppmlink_build_status_request(uint8_t seq, uint8_t* msg) {
  msg[0] = PPMLINK_MSG_STATUS_REQUEST;
  msg[1] = seq;
  return ppmlink_seal(msg, 2u);
}

static inline size_t ppmlink_build_status(uint8_t seq, const struct ppmlink_status* s,
                                          uint8_t* msg) {
  uint8_t* p = msg + 2;
  msg[0] = PPMLINK_MSG_STATUS;
  msg[1] = seq;
  p[0] = s->version;
  p[1] = s->state;
  p[2] = s->last_error;
  p[3] = s->last_seq;
  p[4] = s->reset_cause;
  p[5] = s->channel_count;
  ppmlink_put_u32(p + 6, s->frames_sent);
  ppmlink_put_u16(p + 10, s->bad_packets);
  ppmlink_put_u16(p + 12, s->rejected);
  ppmlink_put_u16(p + 14, s->lost);
  ppmlink_put_u16(p + 16, s->failsafe_events);
  ppmlink_put_u16(p + 18, s->config_crc);
  ppmlink_put_u16(p + 20, s->rx_overruns);
  return ppmlink_seal(msg, 2u + PPMLINK_STATUS_PAYLOAD);
}

/* Checks a decoded message's length and CRC; returns PPMLINK_OK or an error. */
static inline uint8_t ppmlink_check(const uint8_t* msg, size_t len) {
  if (len < 4u) {
    return PPMLINK_ERR_FRAMING;
  }
  if (ppmlink_crc16(msg, len - 2u) != ppmlink_get_u16(msg + len - 2u)) {
    return PPMLINK_ERR_CRC;
  }
  return PPMLINK_OK;
}

/* Validates a configuration against the limits above; both sides call it (the daemon before
 * sending, to fail at config load rather than on the wire). */
static inline uint8_t ppmlink_validate_config(const struct ppmlink_config* c) {
  uint32_t longest_frame;
  uint8_t i;
  if (c->channel_count < 1u || c->channel_count > PPMLINK_MAX_CHANNELS) {
    return PPMLINK_ERR_RANGE;
  }
  if ((c->flags & (uint8_t)~PPMLINK_FLAGS_KNOWN) != 0) {
    return PPMLINK_ERR_RANGE;
  }
  if (c->separator_ticks < PPMLINK_MIN_SEPARATOR_TICKS ||
      c->separator_ticks > PPMLINK_MAX_SEPARATOR_TICKS) {
    return PPMLINK_ERR_RANGE;
  }
  /* A slot must leave an idle gap after its separator pulse. */
  if (c->min_pulse_ticks < PPMLINK_MIN_PULSE_TICKS ||
      c->min_pulse_ticks < c->separator_ticks + PPMLINK_MIN_SEPARATOR_TICKS ||
      c->max_pulse_ticks > PPMLINK_MAX_PULSE_TICKS || c->min_pulse_ticks > c->max_pulse_ticks) {
    return PPMLINK_ERR_RANGE;
  }
  /* The sync gap must stay ≥ 3 ms and longer than any slot even with every channel at max. */
  longest_frame = (uint32_t)c->channel_count * c->max_pulse_ticks;
  if ((uint32_t)c->frame_period_ticks < longest_frame + PPMLINK_MIN_SYNC_TICKS ||
      (uint32_t)c->frame_period_ticks < longest_frame + c->max_pulse_ticks + 1u) {
    return PPMLINK_ERR_RANGE;
  }
  if (c->failsafe_timeout_ms < PPMLINK_MIN_TIMEOUT_MS ||
      c->failsafe_timeout_ms > PPMLINK_MAX_TIMEOUT_MS ||
      (uint32_t)c->failsafe_timeout_ms * 1000u * PPMLINK_TICKS_PER_US < c->frame_period_ticks) {
    return PPMLINK_ERR_RANGE;
  }
  for (i = 0; i < 4u; ++i) {
    if (c->reserved[i] != 0) {
      return PPMLINK_ERR_RANGE;
    }
  }
  for (i = 0; i < c->channel_count; ++i) {
    if (c->failsafe_ticks[i] < c->min_pulse_ticks || c->failsafe_ticks[i] > c->max_pulse_ticks) {
      return PPMLINK_ERR_RANGE;
    }
  }
  return PPMLINK_OK;
}

/* Parses a CONFIG message (already CRC-checked) into *c; validates it. */
static inline uint8_t ppmlink_parse_config(const uint8_t* msg, size_t len,
                                           struct ppmlink_config* c) {
  const uint8_t* p = msg + 2;
  uint8_t i;
  if (len < 4u + PPMLINK_CONFIG_PAYLOAD(1)) {
    return PPMLINK_ERR_LENGTH;
  }
  c->channel_count = p[0];
  if (c->channel_count < 1u || c->channel_count > PPMLINK_MAX_CHANNELS ||
      len != 4u + PPMLINK_CONFIG_PAYLOAD(c->channel_count)) {
    return PPMLINK_ERR_LENGTH;
  }
  c->flags = p[1];
  c->frame_period_ticks = ppmlink_get_u16(p + 2);
  c->separator_ticks = ppmlink_get_u16(p + 4);
  c->min_pulse_ticks = ppmlink_get_u16(p + 6);
  c->max_pulse_ticks = ppmlink_get_u16(p + 8);
  c->failsafe_timeout_ms = ppmlink_get_u16(p + 10);
  c->status_every_frames = p[12];
  for (i = 0; i < 4u; ++i) {
    c->reserved[i] = p[13 + i];
  }
  for (i = 0; i < PPMLINK_MAX_CHANNELS; ++i) {
    c->failsafe_ticks[i] = i < c->channel_count ? ppmlink_get_u16(p + 17 + 2u * i) : 0;
  }
  return ppmlink_validate_config(c);
}

/* Parses a CHANNELS message into ticks[] (PPMLINK_MAX_CHANNELS entries); *count gets the count.
 * Range checks against a configuration are the receiver's (it knows min/max). */
static inline uint8_t ppmlink_parse_channels(const uint8_t* msg, size_t len, uint16_t* ticks,
                                             uint8_t* count) {
  uint8_t i, n;
  if (len < 5u) {
    return PPMLINK_ERR_LENGTH;
  }
  n = msg[2];
  if (n < 1u || n > PPMLINK_MAX_CHANNELS || len != 4u + PPMLINK_CHANNELS_PAYLOAD(n)) {
    return PPMLINK_ERR_LENGTH;
  }
  for (i = 0; i < n; ++i) {
    ticks[i] = ppmlink_get_u16(msg + 3 + 2u * i);
  }
  *count = n;
  return PPMLINK_OK;
}

static inline uint8_t ppmlink_parse_status(const uint8_t* msg, size_t len,
                                           struct ppmlink_status* s) {
  const uint8_t* p = msg + 2;
  if (len != 4u + PPMLINK_STATUS_PAYLOAD) {
    return PPMLINK_ERR_LENGTH;
  }
  s->version = p[0];
  s->state = p[1];
  s->last_error = p[2];
  s->last_seq = p[3];
  s->reset_cause = p[4];
  s->channel_count = p[5];
  s->frames_sent = ppmlink_get_u32(p + 6);
  s->bad_packets = ppmlink_get_u16(p + 10);
  s->rejected = ppmlink_get_u16(p + 12);
  s->lost = ppmlink_get_u16(p + 14);
  s->failsafe_events = ppmlink_get_u16(p + 16);
  s->config_crc = ppmlink_get_u16(p + 18);
  s->rx_overruns = ppmlink_get_u16(p + 20);
  return PPMLINK_OK;
}

/* CRC of a configuration's payload, as the encoder reports it in STATUS.config_crc. */
static inline uint16_t ppmlink_config_crc(const struct ppmlink_config* c) {
  uint8_t p[PPMLINK_CONFIG_PAYLOAD(PPMLINK_MAX_CHANNELS)];
  ppmlink_config_payload(c, p);
  return ppmlink_crc16(p, PPMLINK_CONFIG_PAYLOAD(c->channel_count));
}

#endif /* DECKHAND_PPM_LINK_H */
