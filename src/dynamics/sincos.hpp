#pragma once
// sin and cos of many angles at once, in a loop the compiler vectorizes (the libm call costs about
// 15 ns per joint, a tenth of an ABA call). Cephes' method (S. Moshier): reduction by pi/2 in three
// parts, then minimax polynomials on [-pi/4, pi/4]. Branch-free, and rounding by the 2^52+2^51 trick
// rather than floor(), which SSE2 cannot vectorize. Accurate to about 1 ulp for |x| < 1e5.
#include <cmath>

namespace simplan::detail {

inline void sincosBatch(const double* x, double* s, double* c, int n) {
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: x + kRound - kRound rounds to even
  constexpr double k2OverPi = 0.63661977236758134308;
  constexpr double DP1 = 7.85398125648498535156E-1, DP2 = 3.77489470793079817668E-8,
                   DP3 = 2.69515142907905952645E-15;  // pi/4 = DP1 + DP2 + DP3
  for (int i = 0; i < n; ++i) {
    const double ax = std::fabs(x[i]);
    const double r = (ax * k2OverPi + kRound) - kRound;        // nearest multiple of pi/2
    const double k = r - 4.0 * (((r - 1.5) * 0.25 + kRound) - kRound);  // r mod 4
    const double y = 2.0 * r;                                  // in units of pi/4
    const double z = ((ax - y * DP1) - y * DP2) - y * DP3;
    const double zz = z * z;
    const double ps = ((((( 1.58962301576546568060E-10 * zz - 2.50507477628578072866E-8) * zz +
                          2.75573136213857245213E-6) * zz - 1.98412698295895385996E-4) * zz +
                        8.33333333332211858878E-3) * zz - 1.66666666666666307295E-1);
    const double pc = (((((-1.13585365213876817300E-11 * zz + 2.08757008419747316778E-9) * zz -
                          2.75573141792967388112E-7) * zz + 2.48015872888517045348E-5) * zz -
                        1.38888888888730564116E-3) * zz + 4.16666666666665929218E-2);
    const double sz = z + z * zz * ps;
    const double cz = 1.0 - 0.5 * zz + zz * zz * pc;
    const bool odd = k == 1.0 || k == 3.0;
    const double sv = odd ? cz : sz, cv = odd ? sz : cz;
    const double ss = (k >= 2.0) ? -sv : sv;
    const double cc = (k == 1.0 || k == 2.0) ? -cv : cv;
    s[i] = x[i] < 0 ? -ss : ss;
    c[i] = cc;
  }
}

}  // namespace simplan::detail
