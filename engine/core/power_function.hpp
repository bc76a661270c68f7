#pragma once
// x^y for x > 0 as exp(y ln x), written out in basic IEEE operations (add, multiply, divide, exact scalings)
// so that the AVX-512 bond kernel (bond_kernel_avx512.cpp, power8) repeats it lane by lane and gets the same
// number bit for bit; std::pow has no vector form that does. Used by the elastoplastic law's pre-yield curve
// (bond_law_elastoplastic.hpp), a pow per bond in tension per step.
//   ln x:  x = m 2^k, m in [sqrt(1/2), sqrt(2)), ln m = 2 atanh(s), s = (m - 1) / (m + 1), |s| < 0.1716;
//          the atanh series s (1 + s^2/3 + s^4/5 + ...) to s^24 (remainder < 1e-19)
//   exp y: y = k ln 2 + r, |r| <= ln 2 / 2 (Cody & Waite's split of ln 2), exp r by its Taylor series to
//          r^13 / 13! (remainder < 5e-18), then scaled by 2^k
// Accuracy: a few ulp of exp(y ln x), i.e. a relative error of about 2e-16 (1 + |y ln x|) against the exact
// power (tests/unit/power_function_test.cpp measures it against std::pow). Results below the smallest
// subnormal are 0; x <= 0 gives 0.
#include <bit>
#include <cmath>
#include <cstdint>

namespace gmdem {

namespace power_detail {
inline constexpr double kLn2Hi = 6.93147180369123816490e-01;  // ln 2, high bits (fdlibm): k ln2_hi is exact
inline constexpr double kLn2Lo = 1.90821492927058770002e-10;  // ln 2 - ln2_hi
inline constexpr double kInvLn2 = 1.44269504088896338700e+00;
inline constexpr double kSqrtHalf = 0.70710678118654752440;
inline constexpr double kExpUnderflow = -745.2;  // exp below this rounds to 0 in double
// The atanh series in t = s^2: sum over j = 0 .. 12 of t^j / (2 j + 1).
inline constexpr double kAtanh[13] = {1.0,      1.0 / 3,  1.0 / 5,  1.0 / 7,  1.0 / 9,  1.0 / 11, 1.0 / 13,
                                      1.0 / 15, 1.0 / 17, 1.0 / 19, 1.0 / 21, 1.0 / 23, 1.0 / 25};
// The exponential's Taylor series: sum over j = 0 .. 13 of r^j / j!.
inline constexpr double kExp[14] = {1.0,
                                    1.0,
                                    1.0 / 2,
                                    1.0 / 6,
                                    1.0 / 24,
                                    1.0 / 120,
                                    1.0 / 720,
                                    1.0 / 5040,
                                    1.0 / 40320,
                                    1.0 / 362880,
                                    1.0 / 3628800,
                                    1.0 / 39916800,
                                    1.0 / 479001600,
                                    1.0 / 6227020800.0};

// Both polynomials by Estrin's scheme (pairs, then pairs of pairs, ...): a quarter of Horner's dependency
// chain, the same operations in scalar and vector code. sum over j < N of c[j] t^j, N = 13 or 14.
template <int N>
inline double estrin(const double (&c)[N], double t) {
    static_assert(N == 13 || N == 14);
    const double t2 = t * t, t4 = t2 * t2, t8 = t4 * t4;
    const double b0 = c[0] + c[1] * t, b1 = c[2] + c[3] * t, b2 = c[4] + c[5] * t, b3 = c[6] + c[7] * t,
                 b4 = c[8] + c[9] * t, b5 = c[10] + c[11] * t;
    double b6 = c[12];
    if constexpr (N == 14) b6 = c[12] + c[13] * t;
    const double d0 = (b0 + b1 * t2) + (b2 + b3 * t2) * t4, d1 = (b4 + b5 * t2) + b6 * t4;
    return d0 + d1 * t8;
}
}  // namespace power_detail

// ln x for finite x > 0.
inline double log_of_positive(double x) {
    using namespace power_detail;
    // frexp: x = m 2^k, m in [0.5, 1), exact; by the bits for normal x (the library call for subnormals).
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
    const int biased = static_cast<int>(bits >> 52) & 0x7ff;
    double m;
    double k;
    if (biased != 0) {
        m = std::bit_cast<double>((bits & 0x800fffffffffffffull) | (std::uint64_t{1022} << 52));
        k = static_cast<double>(biased - 1022);
    } else {
        int e = 0;
        m = std::frexp(x, &e);
        k = static_cast<double>(e);
    }
    const bool low = m < kSqrtHalf;  // then m 2 (exact), k - 1: selects, not a branch (random in a sweep)
    m = low ? m * 2.0 : m;
    k = low ? k - 1.0 : k;
    const double s = (m - 1.0) / (m + 1.0);
    const double ln_m = (s + s) * estrin(kAtanh, s * s);
    return k * kLn2Hi + (k * kLn2Lo + ln_m);
}

// exp y for finite y <= 0 (the only range the law needs; larger y are accurate too up to overflow).
inline double exp_of(double y) {
    using namespace power_detail;
    if (y < kExpUnderflow) return 0.0;
    const double k = std::rint(y * kInvLn2);  // to nearest, ties to even (the default rounding mode)
    const double r = (y - k * kLn2Hi) - k * kLn2Lo;
    const double p = estrin(kExp, r);  // in [0.7, 1.42]
    // ldexp(p, k): a multiplication by 2^k, exact while the result is normal; below that the library's
    // single rounding into the subnormals.
    if (k < -1021.0) return std::ldexp(p, static_cast<int>(k));
    return p * std::bit_cast<double>(static_cast<std::uint64_t>(static_cast<int>(k) + 1023) << 52);
}

// x^y for x > 0 (0 for x <= 0), y finite.
inline double power_of_positive(double x, double y) {
    if (!(x > 0)) return 0.0;
    return exp_of(y * log_of_positive(x));
}

}  // namespace gmdem
