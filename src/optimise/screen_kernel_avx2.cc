// The screen's grid pass compiled with -mavx2 (src/CMakeLists.txt), called
// only when the CPU has AVX2 (optimise/stability_screen.cc).
#define RAILSTAB_SCREEN_KERNEL_BODY
#include "optimise/screen_kernel.h"

namespace railstab::screen_kernel {
void CountAvx2(const Input& in, Output& out) { Count(in, out); }
}  // namespace railstab::screen_kernel
