// Complex product without std::complex's NaN/infinity recovery (C99 Annex G:
// operator* falls back to __muldc3 when both parts come out NaN). For the
// finite data of frequency-grid loops the recovery never applies, and the
// check around every product costs more than the product itself.
#pragma once

#include <complex>

namespace railstab {

inline std::complex<double> Mul(std::complex<double> a, std::complex<double> b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}

}  // namespace railstab
