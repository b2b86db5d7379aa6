#include "core/file_names.h"

#include "core/sha256.h"

namespace xmogen {

std::string fileNameWithSuffix(const std::string& name, const std::string& suffix) {
  if (name.size() + suffix.size() <= kMaxFileNameBytes) return name + suffix;
  const std::string tag = "~" + sha256Hex(name).substr(0, 8);
  size_t keep = kMaxFileNameBytes > suffix.size() + tag.size()
                    ? kMaxFileNameBytes - suffix.size() - tag.size()
                    : 0;
  // Back off to the start of a character: a continuation byte (10xxxxxx) would be cut from its
  // lead byte, and the name would no longer be valid UTF-8.
  while (keep > 0 && (static_cast<unsigned char>(name[keep]) & 0xC0) == 0x80) --keep;
  return name.substr(0, keep) + tag + suffix;
}

}  // namespace xmogen
