#include "core/run_control.h"

#include "core/errors.h"

namespace railstab {

void RunControl::ThrowIfCancelled() const {
  if (CancelRequested()) throw Cancelled();
}

}  // namespace railstab
