#pragma once
// Whole-file reads for tests that compare outputs byte for byte.

#include <fstream>
#include <sstream>
#include <string>

namespace deckhand::test {

// The file's bytes, or "" when it cannot be opened (the comparison that follows then fails
// with both sides shown).
inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace deckhand::test
