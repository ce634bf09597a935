#include "cli/command_registry.h"

namespace deckhand::cli {

std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

}  // namespace deckhand::cli
