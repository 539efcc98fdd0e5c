// The spectral sum compiled with -mavx2 (src/CMakeLists.txt), called only when
// the CPU has AVX2 (optimise/spectral_objectives.cc).
#define RAILSTAB_SPECTRAL_KERNEL_BODY
#include "optimise/spectral_kernel.h"

namespace railstab::spectral_kernel {
void SumAvx2(const Input& in, double out[2]) { Sum(in, out); }
}  // namespace railstab::spectral_kernel
