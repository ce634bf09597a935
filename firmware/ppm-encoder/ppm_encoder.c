/*
 * PPM encoder firmware for an ATmega328P at 16 MHz (Arduino Nano class).
 *
 * The daemon sends channel values over the UART (ppm_link.h, 115200 8N1); Timer1 in normal mode
 * toggles OC1A (PB1, Arduino D9) on output compare, so every edge comes from the hardware at an
 * exact timer tick (0.5 µs) whatever the interrupt latency. The compare ISR only schedules the
 * next edge; at the end of each frame's last pulse it plans the next frame: new values, new
 * configuration, failsafe. The main loop decodes packets and answers with STATUS.
 *
 * Until the first CONFIG arrives the pin is an input (high impedance), so a transmitter sees no
 * trainer signal at all and the pilot keeps control; the same happens in failsafe-stop mode
 * (there the pin idles at the configured level and no pulses are sent).
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <avr/wdt.h>
#include <stdint.h>

#include "ppm_link.h"

#ifndef F_CPU
#error "F_CPU must be defined (16000000UL for a Nano)"
#endif

#define PPM_PIN PB1 /* OC1A */
#define RX_RING 128u

/* ---- Shared between the main loop and the Timer1 ISR. Main writes them with interrupts off;
 * the ISR reads them atomically by nature. */
static volatile uint8_t pending_channels; /* new values in pending_ticks */
static volatile uint8_t pending_config;   /* new configuration in next_cfg */
static uint16_t pending_ticks[PPMLINK_MAX_CHANNELS];
static struct ppmlink_config next_cfg;
static volatile uint32_t last_valid_time; /* timer time of the last accepted CHANNELS */
static volatile uint32_t edge_time;       /* timer time of the edge that fired last */
static volatile uint8_t status_due;
static volatile uint8_t state = PPMLINK_STATE_UNCONFIGURED;
static volatile uint32_t frames_sent;
static volatile uint16_t failsafe_events;
static volatile uint16_t rx_overruns;

/* ---- Timer1 ISR only. */
static struct ppmlink_config cfg; /* the active configuration */
static uint8_t configured;
static uint8_t latch_level; /* what the OC1A flip-flop holds (0 after reset) */
static uint16_t active_ticks[PPMLINK_MAX_CHANNELS];
static uint16_t plan_delta[2u * PPMLINK_MAX_CHANNELS + 2u]; /* edge k → edge k+1, in ticks */
static uint8_t plan_edges;
static uint8_t edge_index;  /* the edge OCR1A is set for */
static uint32_t sched_time; /* its timer time */
static uint8_t status_countdown;

/* ---- Main loop only. */
static uint8_t rx_buf[RX_RING];
static volatile uint8_t rx_head; /* written by the RX ISR */
static uint8_t rx_tail;
static struct ppmlink_decoder decoder;
static uint8_t have_seq;
static uint8_t last_seq;
static uint8_t last_error;
static uint16_t bad_packets;
static uint16_t rejected;
static uint16_t lost;
static uint16_t config_crc;
static uint8_t cfg_count; /* channel count and limits of the accepted configuration */
static uint16_t cfg_min_ticks;
static uint16_t cfg_max_ticks;
static uint8_t reset_cause;
static uint8_t tx_seq;

static volatile uint32_t timeout_ticks; /* set with the configuration, read by the ISR */

static void plan_frame(const uint16_t* ticks, uint8_t n, uint16_t separator, uint16_t period) {
  uint16_t used = 0;
  uint8_t k = 0, i;
  for (i = 0; i < n; ++i) {
    plan_delta[k++] = separator;
    plan_delta[k++] = (uint16_t)(ticks[i] - separator);
    used = (uint16_t)(used + ticks[i]);
  }
  plan_delta[k++] = separator; /* the pulse that ends the last channel and opens the sync gap */
  plan_delta[k++] = (uint16_t)(period - used - separator);
  plan_edges = k;
}

/* Puts the OC1A flip-flop and the pin at the idle level `idle` without a pulse: the pin is
 * released (input) while the flip-flop is forced, then driven from PORTB at the new level. */
static void set_idle_level(uint8_t idle) {
  TCCR1A = 0; /* OC1A disconnected: the pin follows PORTB1 */
  if (idle) {
    PORTB |= (uint8_t)(1u << PPM_PIN);
  } else {
    PORTB &= (uint8_t) ~(1u << PPM_PIN);
  }
  if (latch_level != idle) {
    DDRB &= (uint8_t) ~(1u << PPM_PIN);
    TCCR1A = (uint8_t)(1u << COM1A0);
    TCCR1C = (uint8_t)(1u << FOC1A); /* toggles the flip-flop; invisible while the pin is input */
    TCCR1A = 0;
    latch_level = idle;
  }
  DDRB |= (uint8_t)(1u << PPM_PIN);
}

/* Decides the frame that starts at `frame_start` (timer time). Runs at the end of the previous
 * frame's last pulse, so a packet decoded after that moment counts from the following frame. */
static void plan_next_frame(uint32_t frame_start) {
  uint8_t emit;
  if (pending_config) {
    const uint8_t changed = !configured || cfg.channel_count != next_cfg.channel_count ||
                            cfg.flags != next_cfg.flags ||
                            cfg.min_pulse_ticks != next_cfg.min_pulse_ticks ||
                            cfg.max_pulse_ticks != next_cfg.max_pulse_ticks;
    if (!configured || ((cfg.flags ^ next_cfg.flags) & PPMLINK_FLAG_IDLE_HIGH)) {
      set_idle_level((next_cfg.flags & PPMLINK_FLAG_IDLE_HIGH) ? 1u : 0u);
    }
    cfg = next_cfg;
    pending_config = 0;
    configured = 1;
    status_countdown = cfg.status_every_frames;
    if (changed) {
      state = PPMLINK_STATE_WAITING; /* old values may not fit the new limits: wait for new */
    }
  }
  if (pending_channels) {
    uint8_t i;
    for (i = 0; i < cfg.channel_count; ++i) {
      active_ticks[i] = pending_ticks[i];
    }
    pending_channels = 0;
    state = PPMLINK_STATE_RUNNING;
  } else if (state == PPMLINK_STATE_RUNNING &&
             (uint32_t)(frame_start - last_valid_time) >= timeout_ticks) {
    state = (cfg.flags & PPMLINK_FLAG_FAILSAFE_STOP) ? PPMLINK_STATE_FAILSAFE_STOP
                                                     : PPMLINK_STATE_FAILSAFE_HOLD;
    ++failsafe_events;
  }

  emit = state == PPMLINK_STATE_RUNNING || state == PPMLINK_STATE_FAILSAFE_HOLD;
  if (emit) {
    plan_frame(state == PPMLINK_STATE_RUNNING ? active_ticks : cfg.failsafe_ticks,
               cfg.channel_count, cfg.separator_ticks, cfg.frame_period_ticks);
    TCCR1A = (uint8_t)(1u << COM1A0); /* toggle OC1A on compare */
    ++frames_sent;
  } else {
    /* Same decision rhythm, no pulses: compares keep firing with OC1A disconnected. */
    const uint16_t period = configured ? cfg.frame_period_ticks : 45000u;
    plan_delta[0] = 400u;
    plan_delta[1] = (uint16_t)(period - 400u);
    plan_edges = 2;
    TCCR1A = 0;
  }
  if (configured && cfg.status_every_frames != 0 && --status_countdown == 0) {
    status_countdown = cfg.status_every_frames;
    status_due = 1;
  }
}

ISR(TIMER1_COMPA_vect) {
  /* Edge `edge_index` of the plan has just happened in hardware at `sched_time`. */
  const uint32_t fired = sched_time;
  edge_time = fired;
  if (edge_index + 1u == plan_edges) {
    /* The last pulse of the frame has ended: the sync gap is ≥ 3 ms, plan the next frame. */
    const uint32_t next_start = fired + plan_delta[edge_index];
    plan_next_frame(next_start);
    edge_index = 0;
    sched_time = next_start;
  } else {
    sched_time = fired + plan_delta[edge_index];
    ++edge_index;
  }
  OCR1A = (uint16_t)sched_time;
}

ISR(USART_RX_vect) {
  /* A byte with a framing error is kept: it is garbage, and the frame it lands in fails its
   * CRC, which is where garbage is counted. */
  const uint8_t byte = UDR0;
  const uint8_t next = (uint8_t)((rx_head + 1u) % RX_RING);
  if (next == rx_tail) {
    ++rx_overruns;
    return;
  }
  rx_buf[rx_head] = byte;
  rx_head = next;
}

static uint32_t now_ticks(void) {
  uint32_t t;
  uint16_t tcnt;
  const uint8_t sreg = SREG;
  cli();
  tcnt = TCNT1;
  t = edge_time + (uint16_t)(tcnt - (uint16_t)edge_time);
  SREG = sreg;
  return t;
}

static void uart_init(void) {
  const uint16_t ubrr = (uint16_t)((F_CPU + 4ul * PPMLINK_BAUD) / (8ul * PPMLINK_BAUD) - 1ul);
  /* U2X before the divisor: simavr derives its byte time when UBRR0L is written. */
  UCSR0A = (uint8_t)(1u << U2X0);
  UBRR0H = (uint8_t)(ubrr >> 8);
  UBRR0L = (uint8_t)ubrr;
  UCSR0C = (uint8_t)((1u << UCSZ01) | (1u << UCSZ00)); /* 8N1 */
  UCSR0B = (uint8_t)((1u << RXEN0) | (1u << TXEN0) | (1u << RXCIE0));
}

static void uart_write(const uint8_t* p, uint8_t n) {
  uint8_t i;
  for (i = 0; i < n; ++i) {
    while ((UCSR0A & (uint8_t)(1u << UDRE0)) == 0) {
    }
    UDR0 = p[i];
  }
}

static void send_status(void) {
  struct ppmlink_status s;
  uint8_t msg[PPMLINK_MAX_MESSAGE];
  uint8_t frame[PPMLINK_MAX_FRAME];
  uint8_t sreg = SREG;
  size_t len;
  cli();
  s.state = state;
  s.frames_sent = frames_sent;
  s.failsafe_events = failsafe_events;
  s.rx_overruns = rx_overruns;
  status_due = 0;
  SREG = sreg;
  s.version = PPMLINK_VERSION;
  s.last_error = last_error;
  s.last_seq = last_seq;
  s.reset_cause = reset_cause;
  s.channel_count = cfg_count;
  s.bad_packets = bad_packets;
  s.rejected = rejected;
  s.lost = lost;
  s.config_crc = config_crc;
  len = ppmlink_build_status(tx_seq++, &s, msg);
  len = ppmlink_frame(msg, len, frame, sizeof frame);
  uart_write(frame, (uint8_t)len);
}

static void reject(uint8_t error) {
  ++rejected;
  last_error = error;
}

/* Sequence bookkeeping for CHANNELS and STATUS_REQUEST; returns 0 for a duplicate. */
static uint8_t accept_seq(uint8_t seq) {
  if (have_seq) {
    if (seq == last_seq) {
      reject(PPMLINK_ERR_DUPLICATE);
      return 0;
    }
    lost = (uint16_t)(lost + (uint8_t)(seq - last_seq - 1u));
  }
  have_seq = 1;
  last_seq = seq;
  return 1;
}

static void handle_config(const uint8_t* msg, uint8_t len) {
  struct ppmlink_config c;
  const uint8_t err = ppmlink_parse_config(msg, len, &c);
  if (err != PPMLINK_OK) {
    reject(err);
    send_status();
    return;
  }
  cli();
  next_cfg = c;
  pending_config = 1;
  pending_channels = 0;
  timeout_ticks = (uint32_t)c.failsafe_timeout_ms * 1000ul * PPMLINK_TICKS_PER_US;
  sei();
  cfg_count = c.channel_count;
  cfg_min_ticks = c.min_pulse_ticks;
  cfg_max_ticks = c.max_pulse_ticks;
  config_crc = ppmlink_crc16(msg + 2, (size_t)(len - 4u));
  have_seq = 1; /* a CONFIG restarts the sequence: the daemon may have restarted */
  last_seq = msg[1];
  last_error = PPMLINK_OK;
  send_status(); /* the acknowledgement */
}

static void handle_channels(const uint8_t* msg, uint8_t len) {
  uint16_t ticks[PPMLINK_MAX_CHANNELS];
  uint8_t n = 0, i, err;
  if (cfg_count == 0) {
    reject(PPMLINK_ERR_NOT_CONFIGURED);
    return;
  }
  err = ppmlink_parse_channels(msg, len, ticks, &n);
  if (err != PPMLINK_OK) {
    reject(err);
    return;
  }
  if (n != cfg_count) {
    reject(PPMLINK_ERR_COUNT);
    return;
  }
  for (i = 0; i < n; ++i) {
    if (ticks[i] < cfg_min_ticks || ticks[i] > cfg_max_ticks) {
      reject(PPMLINK_ERR_RANGE);
      return;
    }
  }
  if (!accept_seq(msg[1])) {
    return;
  }
  {
    const uint32_t t = now_ticks();
    cli();
    for (i = 0; i < n; ++i) {
      pending_ticks[i] = ticks[i];
    }
    pending_channels = 1;
    last_valid_time = t;
    sei();
  }
}

static void handle_message(const uint8_t* msg, uint8_t len) {
  const uint8_t err = ppmlink_check(msg, len);
  if (err != PPMLINK_OK) {
    ++bad_packets;
    last_error = err;
    return;
  }
  switch (msg[0]) {
    case PPMLINK_MSG_CONFIG: handle_config(msg, len); break;
    case PPMLINK_MSG_CHANNELS: handle_channels(msg, len); break;
    case PPMLINK_MSG_STATUS_REQUEST:
      if (len != 4u) {
        reject(PPMLINK_ERR_LENGTH);
      } else if (accept_seq(msg[1])) {
        send_status();
      }
      break;
    default: reject(PPMLINK_ERR_TYPE); break;
  }
}

int main(void) {
  reset_cause = MCUSR;
  MCUSR = 0;
  wdt_disable();

  uart_init();
  ppmlink_decoder_reset(&decoder);

  /* Timer1: normal mode, F_CPU/8 = 2 MHz (0.5 µs ticks), OC1A disconnected until configured.
   * Start as if a stopped frame's last edge were due at tick 400: its ISR plans the first frame. */
  plan_delta[0] = 400u;
  plan_delta[1] = 45000u - 400u;
  plan_edges = 2;
  edge_index = 1;
  edge_time = 0;
  sched_time = 400u;
  status_countdown = 1;
  TCCR1A = 0;
  TCNT1 = 0;
  OCR1A = (uint16_t)sched_time;
  TIFR1 = (uint8_t)(1u << OCF1A);
  TIMSK1 = (uint8_t)(1u << OCIE1A);
  TCCR1B = (uint8_t)(1u << CS11);

  /* The compare interrupt wakes the loop at least every frame, far inside the 250 ms. */
  wdt_enable(WDTO_250MS);
  set_sleep_mode(SLEEP_MODE_IDLE);
  sei();

  for (;;) {
    wdt_reset();
    while (rx_tail != rx_head) {
      const uint8_t byte = rx_buf[rx_tail];
      uint8_t r;
      rx_tail = (uint8_t)((rx_tail + 1u) % RX_RING);
      r = ppmlink_decoder_feed(&decoder, byte);
      if (r == PPMLINK_FEED_FRAME) {
        handle_message(decoder.buf, decoder.len);
        ppmlink_decoder_consumed(&decoder);
      } else if (r == PPMLINK_FEED_BAD) {
        ++bad_packets;
        last_error = PPMLINK_ERR_FRAMING;
      }
    }
    if (status_due) {
      send_status();
    }
    cli();
    if (rx_tail == rx_head && !status_due) {
      sleep_enable();
      sei(); /* the instruction after sei runs before any interrupt: no lost wake-up */
      sleep_cpu();
      sleep_disable();
    }
    sei();
  }
}
