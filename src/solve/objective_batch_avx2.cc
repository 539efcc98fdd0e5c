// The batched objective kernel compiled with -mavx2 (src/CMakeLists.txt),
// called only when the CPU has AVX2 (solve/objective_batch.cc).
#define RAILSTAB_OBJECTIVE_KERNEL_BODY
#include "solve/objective_batch_kernel.h"

namespace railstab::objective_batch {
void KernelAvx2(const KernelInput& in, double (*out)[2]) { Dispatch(in, out); }
}  // namespace railstab::objective_batch
