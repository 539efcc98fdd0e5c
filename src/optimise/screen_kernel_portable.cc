// The screen's grid pass with the project's flags (optimise/screen_kernel.h).
#define RAILSTAB_SCREEN_KERNEL_BODY
#include "optimise/screen_kernel.h"

namespace railstab::screen_kernel {
void CountPortable(const Input& in, Output& out) { Count(in, out); }
}  // namespace railstab::screen_kernel
