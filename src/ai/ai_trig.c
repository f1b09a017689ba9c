/*
 * ai_trig.c - integer trigonometry for the heading-based odometry.
 *
 * Angles are millidegrees (mdeg), counter-clockwise; sines are Q14
 * (16384 = 1).  A table of the sine at every whole degree from 0 to 90,
 * interpolated linearly in between: the error of the chord over one
 * degree is under 4e-5, a tenth of a millimetre a metre, far below what
 * the encoders and the mouse resolve.  The arc tangent is the same kind
 * of table over the first octant (atan of k/64), folded into the others.
 * No floating point, no division by anything but constants and the one
 * the arc tangent needs.
 */
#include "ai_internal.h"

static const int16_t sin_deg[91] = {
    0, 286, 572, 857, 1143, 1428, 1713, 1997, 2280, 2563,
    2845, 3126, 3406, 3686, 3964, 4240, 4516, 4790, 5063, 5334,
    5604, 5872, 6138, 6402, 6664, 6924, 7182, 7438, 7692, 7943,
    8192, 8438, 8682, 8923, 9162, 9397, 9630, 9860, 10087, 10311,
    10531, 10749, 10963, 11174, 11381, 11585, 11786, 11982, 12176, 12365,
    12551, 12733, 12911, 13085, 13255, 13421, 13583, 13741, 13894, 14044,
    14189, 14330, 14466, 14598, 14726, 14849, 14968, 15082, 15191, 15296,
    15396, 15491, 15582, 15668, 15749, 15826, 15897, 15964, 16026, 16083,
    16135, 16182, 16225, 16262, 16294, 16322, 16344, 16362, 16374, 16382,
    16384,
};

/* atan(k / 64) in centidegrees, k = 0..64 */
static const uint16_t atan_tab[65] = {
       0,   90,  179,  268,  358,  447,  536,  624,  713,  800,  888,  975, 1062,
    1148, 1234, 1319, 1404, 1488, 1571, 1653, 1735, 1817, 1897, 1977, 2056, 2134,
    2211, 2287, 2363, 2438, 2511, 2584, 2657, 2728, 2798, 2867, 2936, 3003, 3070,
    3136, 3201, 3264, 3327, 3390, 3451, 3511, 3571, 3629, 3687, 3744, 3800, 3855,
    3909, 3963, 4016, 4067, 4119, 4169, 4218, 4267, 4315, 4363, 4409, 4455, 4500,
};

int32_t ai_norm(int32_t mdeg)
{
    while (mdeg > 180000L) mdeg -= 360000L;
    while (mdeg <= -180000L) mdeg += 360000L;
    return mdeg;
}

/* sin over 0..90000 mdeg */
static int16_t sin_q1(int32_t a)
{
    int32_t d = a / 1000, f = a % 1000;
    if (d >= 90) return sin_deg[90];
    return (int16_t)(sin_deg[d] + ((int32_t)(sin_deg[d + 1] - sin_deg[d]) * f + 500) / 1000);
}

int16_t ai_sin(int32_t mdeg)
{
    int32_t a = ai_norm(mdeg);
    bool neg = a < 0;
    if (neg) a = -a;
    if (a > 90000L) a = 180000L - a;
    int16_t s = sin_q1(a);
    return neg ? (int16_t)-s : s;
}

int16_t ai_cos(int32_t mdeg) { return ai_sin(mdeg + 90000L); }

int32_t ai_atan2(int32_t y, int32_t x)
{
    if (x == 0 && y == 0) return 0;
    uint32_t ax = (uint32_t)(x < 0 ? -x : x), ay = (uint32_t)(y < 0 ? -y : y);
    bool swap = ay > ax;
    uint32_t num = swap ? ax : ay, den = swap ? ay : ax;
    /* num / den in 1/4096ths, then the table at 1/64ths, interpolated */
    while (num > 0xFFFFFul) {
        num >>= 1;
        den >>= 1;
    }
    uint32_t q = num * 4096u / den; /* 0..4096 */
    uint32_t k = q / 64u, f = q % 64u;
    int32_t c = k >= 64 ? (int32_t)atan_tab[64] : (int32_t)atan_tab[k] + ((int32_t)(atan_tab[k + 1] - atan_tab[k]) * (int32_t)f + 32) / 64;
    int32_t a = c * 10; /* mdeg, 0..45000 */
    if (swap) a = 90000L - a;
    if (x < 0) a = 180000L - a;
    return y < 0 ? -a : a;
}

/* v * s / 16384, rounded, without overflow for any |v| up to 2^30 */
static int32_t mul_q14(int32_t v, int16_t s)
{
    int32_t q = v / 16384, r = v % 16384;
    int32_t p = r * s;
    return q * s + (p + (p >= 0 ? 8192 : -8192)) / 16384;
}

int32_t ai_mul_sin(int32_t v, int32_t mdeg) { return mul_q14(v, ai_sin(mdeg)); }
int32_t ai_mul_cos(int32_t v, int32_t mdeg) { return mul_q14(v, ai_cos(mdeg)); }
int32_t ai_along(int32_t dx, int32_t dy, int32_t mdeg) { return ai_mul_cos(dx, mdeg) + ai_mul_sin(dy, mdeg); }
int32_t ai_across(int32_t dx, int32_t dy, int32_t mdeg) { return -ai_mul_sin(dx, mdeg) + ai_mul_cos(dy, mdeg); }

/* Integer square root, bit by bit. */
uint32_t ai_isqrt32(uint32_t v)
{
    uint32_t r = 0, bit = 1ul << 30;
    while (bit > v) bit >>= 2;
    while (bit) {
        if (v >= r + bit) {
            v -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return r;
}
