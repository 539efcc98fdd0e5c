// The batched objective kernel with the project's flags (solve/objective_batch_kernel.h).
#define RAILSTAB_OBJECTIVE_KERNEL_BODY
#include "solve/objective_batch_kernel.h"

namespace railstab::objective_batch {
void KernelPortable(const KernelInput& in, double (*out)[2]) { Dispatch(in, out); }
}  // namespace railstab::objective_batch
