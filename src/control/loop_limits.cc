#include "control/loop_limits.h"

#include <fmt/format.h>

#include "control/delay_line.h"
#include "core/errors.h"

namespace railstab {

void RequireDelayWithinLimit(std::string_view delay_field, double delay,
                             std::string_view sample_time_field, double sample_time) {
  const int held = SplitDelay(delay, sample_time).slots();
  if (held > kMaxDelaySamples) {
    throw ResourceExhausted(fmt::format(
        "{} ({} s) / {} ({} s) puts {} commands in the delay line of the sampled-data loop; "
        "this server allows at most {} (the closed-loop eigenproblem grows by two states per "
        "command)",
        delay_field, delay, sample_time_field, sample_time, held, kMaxDelaySamples));
  }
}

}  // namespace railstab
