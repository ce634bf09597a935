#pragma once
// Runs the PPM-encoder firmware ELF in simavr, cycle-accurately: bytes go into its UART at the
// wire rate, every change of the PPM pin (PB1 / OC1A) is recorded with its CPU cycle, and the
// firmware's UART output is collected. Test-only; thread-bound (simavr is single-threaded).
#include <cstdint>
#include <deque>
#include <span>
#include <string>
#include <vector>

struct avr_t;
struct avr_irq_t;

namespace deckhand::test {

struct PinEdge {
  std::uint64_t cycle = 0;
  int level = 0;  // level after the edge
};

class AvrSim {
 public:
  static constexpr std::uint64_t kHz = 16'000'000;
  // UBRR = 16 with U2X at 16 MHz is 117647 baud. simavr's UART always counts a parity bit
  // (11 bits a byte for 8N1), so bytes are fed at its rate: a faster feed would pile up in its
  // 64-byte input FIFO during long bursts. The real wire is 10 % faster, never slower.
  static constexpr std::uint64_t kCyclesPerByte = 11 * 8 * 17;

  explicit AvrSim(const std::string& elf_path);
  AvrSim(const AvrSim&) = delete;
  AvrSim& operator=(const AvrSim&) = delete;
  ~AvrSim();

  std::uint64_t cycle() const;
  static std::uint64_t us_to_cycles(double us) { return static_cast<std::uint64_t>(us * 16.0); }
  static double cycles_to_us(std::uint64_t c) { return static_cast<double>(c) / 16.0; }

  // Runs the simulation until `cycle` (or until the firmware stops, which fails the test).
  void run_until(std::uint64_t cycle);
  void run_for_us(double us) { run_until(cycle() + us_to_cycles(us)); }

  // Queues bytes on the wire behind what is already queued; returns the cycle at which the last
  // one has been delivered to the UART.
  std::uint64_t send(std::span<const std::uint8_t> bytes);

  const std::vector<PinEdge>& edges() const { return edges_; }
  // Bytes the firmware has transmitted since the last call.
  std::vector<std::uint8_t> take_uart_output();
  bool crashed() const { return crashed_; }

 private:
  static void on_pin(avr_irq_t* irq, std::uint32_t value, void* self);
  static void on_uart_out(avr_irq_t* irq, std::uint32_t value, void* self);
  static std::uint64_t on_stop_timer(avr_t* avr, std::uint64_t when, void* self);
  static std::uint64_t on_wire_timer(avr_t* avr, std::uint64_t when, void* self);

  avr_t* avr_ = nullptr;
  avr_irq_t* uart_in_ = nullptr;
  std::vector<PinEdge> edges_;
  int last_level_ = -1;
  std::vector<std::uint8_t> uart_out_;
  struct Queued {
    std::uint64_t due;
    std::uint8_t byte;
  };
  std::deque<Queued> wire_;
  std::uint64_t wire_free_at_ = 0;
  bool crashed_ = false;
};

}  // namespace deckhand::test
