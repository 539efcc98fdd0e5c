// The spectral sum with the project's flags (optimise/spectral_kernel.h).
#define RAILSTAB_SPECTRAL_KERNEL_BODY
#include "optimise/spectral_kernel.h"

namespace railstab::spectral_kernel {
void SumPortable(const Input& in, double out[2]) { Sum(in, out); }
}  // namespace railstab::spectral_kernel
