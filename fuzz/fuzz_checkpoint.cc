// Bytes -> the optimisation checkpoint parser (Checkpoint::Parse). Garbage
// must be an InvalidArgument; a crash, sanitizer report, unbounded
// allocation (libFuzzer's -rss_limit_mb / -malloc_limit_mb) or a hang is a
// finding. What it accepts must serialise and parse back to the same text.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/errors.h"
#include "optimise/pid_optimisation.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  railstab::Checkpoint checkpoint;
  try {
    checkpoint = railstab::Checkpoint::Parse(text);
  } catch (const railstab::InvalidArgument&) {
    return 0;
  }
  // Outside the try: the parser must read back anything it accepted.
  const std::string again = checkpoint.Serialise();
  if (railstab::Checkpoint::Parse(again).Serialise() != again) std::abort();
  return 0;
}
