#include "avr_sim.h"

#include <avr_ioport.h>
#include <avr_uart.h>
#include <sim_avr.h>
#include <sim_elf.h>
#include <sim_irq.h>

#include <stdexcept>

// simavr 1.6 keeps its IRQ tables, notify hooks and the ELF's symbol names until exit:
// avr_terminate() frees none of them. LeakSanitizer (asan preset) is told to ignore allocations
// made inside libsimavr only; a leak in our own code still fails the test.
extern "C" __attribute__((visibility("default"), used)) const char* __lsan_default_suppressions() {
  return "leak:libsimavr.so\n";
}

namespace deckhand::test {

namespace {
// simavr's default sleep callback sleeps in wall-clock time to keep pace with the simulated
// CPU; the tests want the simulation as fast as it runs.
void no_sleep(avr_t*, avr_cycle_count_t) {}
}  // namespace

AvrSim::AvrSim(const std::string& elf_path) {
  elf_firmware_t firmware{};
  if (elf_read_firmware(elf_path.c_str(), &firmware) != 0) {
    throw std::runtime_error("cannot read firmware ELF " + elf_path);
  }
  avr_ = avr_make_mcu_by_name("atmega328p");
  if (avr_ == nullptr) {
    throw std::runtime_error("simavr has no atmega328p core");
  }
  avr_->log = LOG_NONE;
  avr_init(avr_);
  avr_->log = LOG_NONE;
  avr_->frequency = static_cast<std::uint32_t>(kHz);
  avr_load_firmware(avr_, &firmware);
  avr_->sleep = no_sleep;

  avr_irq_t* pin = avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ('B'), 1);
  avr_irq_register_notify(pin, &AvrSim::on_pin, this);

  std::uint32_t flags = 0;
  avr_ioctl(avr_, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~static_cast<std::uint32_t>(AVR_UART_FLAG_STDIO);
  avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                          &AvrSim::on_uart_out, this);
  uart_in_ = avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
}

AvrSim::~AvrSim() {
  if (avr_ != nullptr) {
    avr_terminate(avr_);
    free(avr_);
  }
}

std::uint64_t AvrSim::cycle() const {
  return avr_->cycle;
}

void AvrSim::run_until(std::uint64_t target) {
  if (avr_->cycle >= target) {
    return;
  }
  // A sleeping core jumps to its next timer event; a timer at the target stops it there.
  avr_cycle_timer_register(avr_, target - avr_->cycle, &AvrSim::on_stop_timer, this);
  while (avr_->cycle < target) {
    const int state = avr_run(avr_);
    if (state == cpu_Done || state == cpu_Crashed) {
      crashed_ = true;
      throw std::runtime_error("firmware stopped (state " + std::to_string(state) + ")");
    }
  }
}

std::uint64_t AvrSim::send(std::span<const std::uint8_t> bytes) {
  const bool idle = wire_.empty();
  std::uint64_t t = std::max(wire_free_at_, avr_->cycle);
  for (std::uint8_t b : bytes) {
    t += kCyclesPerByte;
    wire_.push_back({t, b});
  }
  wire_free_at_ = t;
  if (idle && !wire_.empty()) {
    avr_cycle_timer_register(avr_, wire_.front().due - avr_->cycle, &AvrSim::on_wire_timer, this);
  }
  return t;
}

std::uint64_t AvrSim::on_wire_timer(avr_t* avr, std::uint64_t when, void* param) {
  auto* self = static_cast<AvrSim*>(param);
  while (!self->wire_.empty() && self->wire_.front().due <= when) {
    avr_raise_irq(self->uart_in_, self->wire_.front().byte);
    self->wire_.pop_front();
  }
  (void)avr;
  return self->wire_.empty() ? 0 : self->wire_.front().due;
}

std::uint64_t AvrSim::on_stop_timer(avr_t*, std::uint64_t, void*) {
  return 0;
}

void AvrSim::on_pin(avr_irq_t*, std::uint32_t value, void* param) {
  auto* self = static_cast<AvrSim*>(param);
  const int level = (value & 1u) != 0 ? 1 : 0;
  if (level != self->last_level_) {
    self->last_level_ = level;
    self->edges_.push_back({self->avr_->cycle, level});
  }
}

void AvrSim::on_uart_out(avr_irq_t*, std::uint32_t value, void* param) {
  static_cast<AvrSim*>(param)->uart_out_.push_back(static_cast<std::uint8_t>(value));
}

std::vector<std::uint8_t> AvrSim::take_uart_output() {
  std::vector<std::uint8_t> out;
  out.swap(uart_out_);
  return out;
}

}  // namespace deckhand::test
