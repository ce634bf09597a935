#include "drivers/ppm/gpio_line.h"

#include <fcntl.h>
#include <linux/gpio.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace deckhand {

std::unique_ptr<GpioChipLine> GpioChipLine::open(const std::string& chip_path, int offset,
                                                 int initial_level, std::string* error) {
  auto fail = [&](int err) -> std::unique_ptr<GpioChipLine> {
    if (error != nullptr) {
      *error = chip_path + " line " + std::to_string(offset) + ": " + std::strerror(err);
    }
    return nullptr;
  };
  const int chip = ::open(chip_path.c_str(), O_RDWR | O_CLOEXEC);
  if (chip < 0) {
    return fail(errno);
  }
  gpio_v2_line_request req{};
  req.offsets[0] = static_cast<__u32>(offset);
  req.num_lines = 1;
  std::strncpy(req.consumer, "deckhand-ppm", sizeof req.consumer - 1);
  req.config.flags = GPIO_V2_LINE_FLAG_OUTPUT;
  req.config.num_attrs = 1;
  req.config.attrs[0].attr.id = GPIO_V2_LINE_ATTR_ID_OUTPUT_VALUES;
  req.config.attrs[0].attr.values = initial_level != 0 ? 1u : 0u;
  req.config.attrs[0].mask = 1u;
  const int rc = ::ioctl(chip, GPIO_V2_GET_LINE_IOCTL, &req);
  const int err = errno;
  ::close(chip);  // the line request keeps its own fd
  if (rc != 0) {
    return fail(err);
  }
  return std::make_unique<GpioChipLine>(req.fd);
}

GpioChipLine::~GpioChipLine() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

int GpioChipLine::set(int level) noexcept {
  gpio_v2_line_values v{};
  v.mask = 1u;
  v.bits = level != 0 ? 1u : 0u;
  if (::ioctl(fd_, GPIO_V2_LINE_SET_VALUES_IOCTL, &v) != 0) {
    return -errno;
  }
  return 0;
}

}  // namespace deckhand
