#pragma once
// One output line of a GPIO chip through the Linux GPIO character device, v2 uAPI
// (linux/gpio.h: GPIO_V2_GET_LINE_IOCTL with GPIO_V2_LINE_FLAG_OUTPUT, then
// GPIO_V2_LINE_SET_VALUES_IOCTL per edge). GpioLine is the seam the GPIO emitter is tested
// through. Thread-bound; the chip line is released on destruction.
#include <memory>
#include <string>

namespace deckhand {

class GpioLine {
 public:
  virtual ~GpioLine() = default;
  // Sets the physical level (0/1); 0 or -errno. Never allocates.
  virtual int set(int level) noexcept = 0;
};

class GpioChipLine final : public GpioLine {
 public:
  // Requests `offset` on `chip_path` (/dev/gpiochipN) as an output at `initial_level`;
  // nullptr with `error` ("PATH line N: reason") on failure.
  static std::unique_ptr<GpioChipLine> open(const std::string& chip_path, int offset,
                                            int initial_level, std::string* error);
  explicit GpioChipLine(int line_fd) noexcept : fd_(line_fd) {}
  GpioChipLine(const GpioChipLine&) = delete;
  GpioChipLine& operator=(const GpioChipLine&) = delete;
  ~GpioChipLine() override;
  int set(int level) noexcept override;

 private:
  int fd_;
};

}  // namespace deckhand
