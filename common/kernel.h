/* kern: SPH smoothing kernels with compact support R = 2h (cubic B-spline, Wendland C2).
 *
 * kern_w(k, r) is W(r); kern_dwr(k, r) is W'(r)/r, so that grad_i W_ij = kern_dwr * (x_i - x_j).
 * Both return 0 for r >= R. Each kernel's formula is written once (KERN_FORMULAS below) and made
 * into a float32 form for the pair loop's lanes (kern_wq_f, kern_dwrq_f: in q = r/h, without the
 * normalisation) and a double form (kern_wq_d, kern_dwrq_d) that kern_w and kern_dwr normalise.
 * One enum (kern_type) names the kernels everywhere: the case file's [numerics] kernel holds one,
 * and the solver's physics table (stages/solve/physics.c) has a row for each. The functions are
 * static inline: the solver's pair loop calls them with a constant kernel type so that the
 * compiler drops the other branch. */
#ifndef SPATE_KERNEL_H
#define SPATE_KERNEL_H

#include <math.h>

enum kern_type { KERN_CUBIC = 0, KERN_WENDLAND = 1, KERN_N };

typedef struct {
    int type, dim;
    double h, R;       /* smoothing length and support radius 2h (m) */
    double sigma;      /* normalisation (1/m^dim) */
    double inv_h;
} kern;

static inline void kern_init(kern *k, int type, int dim, double h) {
    k->type = type;
    k->dim = dim;
    k->h = h;
    k->R = 2 * h;
    k->inv_h = 1 / h;
    if (type == KERN_CUBIC)
        k->sigma = dim == 2 ? 10.0 / (7.0 * M_PI * h * h) : 1.0 / (M_PI * h * h * h);
    else
        k->sigma = dim == 2 ? 7.0 / (4.0 * M_PI * h * h) : 21.0 / (16.0 * M_PI * h * h * h);
}

/* The kernels' formulas, each written once here for a scalar type T: KERN_FORMULAS(T, SUF) makes
 * kern_wq_SUF and kern_dwrq_SUF, for float (SUF f: the pair loop's vector lanes) and double (SUF
 * d: the wall integrals' tables, the monitors). Both are functions of q = r/h without branches
 * (kt a constant: the other kernel's code drops out), times a scale s:
 *   kern_wq(kt, s, q)              = s W(r) / sigma                        (0 for q >= 2)
 *   kern_dwrq(kt, s, q, hr, by_hr) = s (W'(r)/r) h^2 / sigma, finite at r = 0 (0 for q >= 2)
 * The double forms below (kern_w_t, kern_dwr_t) pass the normalisation as s (sigma, and
 * sigma/h^2); the pair loop passes 1 and multiplies by its own float32 constants. s stands
 * first in every product, in the order the terms were rounded in before these were one
 * definition, so that 1 * x folds away and each form rounds as it did (bit for bit), with one
 * exception: the double cubic W below q = 1 was the expanded polynomial 1 - 3/2 q^2 + 3/4 q^3,
 * which rounds differently from the truncated powers (76 % of the values differ, by at most
 * 9.2e-16 sigma; mean error against long double 1.8e-16 relative instead of 0.8e-16). W enters
 * only the SA tables of the Shepard sum and the wall pressure, which the solver keeps as float32
 * sums, so the nine check cases and the demo's monitors stay bit for bit. The cubic's outer piece
 * divides by q when by_hr is 0 (the double forms) and multiplies by hr = h/r, which the pair loop
 * has for every pair, when it is 1.
 *   cubic B-spline: W/sigma = 1/4 (2-q)^3_+ - (1-q)^3_+; (W'/r) h^2/sigma = -3 + 9/4 q for q < 1,
 *                   -3/4 (2-q)^2 / q for 1 <= q < 2;
 *   Wendland C2:    W/sigma = (1-q/2)^4_+ (2q+1); (W'/r) h^2/sigma = -5 (1-q/2)^3_+. */
#define KERN_FORMULAS(T, SUF)                                                                  \
    static inline __attribute__((always_inline)) T kern_wq_##SUF(const int kt, T s, T q) {      \
        if (kt == KERN_CUBIC) {                                                                \
            T a = 2 - q, b = 1 - q;                                                            \
            a = a > 0 ? a : 0;                                                                 \
            b = b > 0 ? b : 0;                                                                 \
            return s * (T)0.25 * a * a * a - s * b * b * b;                                    \
        }                                                                                      \
        T a = 1 - (T)0.5 * q;                                                                  \
        a = a > 0 ? a : 0;                                                                     \
        T a2 = a * a;                                                                          \
        return s * a2 * a2 * (2 * q + 1);                                                      \
    }                                                                                          \
    static inline __attribute__((always_inline)) T kern_dwrq_##SUF(const int kt, T s, T q,      \
                                                                   T hr, const int by_hr) {    \
        if (kt == KERN_CUBIC) {                                                                \
            T a = 2 - q;                                                                       \
            a = a > 0 ? a : 0;                                                                 \
            T inner = s * (-3 + (T)2.25 * q), outer = -s * (T)0.75 * a * a;                    \
            outer = by_hr ? outer * hr : outer / q;                                            \
            return q < 1 ? inner : outer;                                                      \
        }                                                                                      \
        T a = 1 - (T)0.5 * q;                                                                  \
        a = a > 0 ? a : 0;                                                                     \
        return -5 * s * a * a * a;                                                             \
    }
KERN_FORMULAS(float, f)
KERN_FORMULAS(double, d)
#undef KERN_FORMULAS

/* W(r) for a kernel of the given type (pass a constant for specialisation). */
static inline double kern_w_t(const kern *k, int type, double r) {
    double q = r * k->inv_h;
    if (q >= 2) return 0;
    return kern_wq_d(type, k->sigma, q);
}

/* W'(r)/r (<= 0), finite at r = 0. */
static inline double kern_dwr_t(const kern *k, int type, double r) {
    double q = r * k->inv_h;
    if (q >= 2) return 0;
    return kern_dwrq_d(type, k->sigma * k->inv_h * k->inv_h, q, 0, 0);
}

static inline double kern_w(const kern *k, double r) { return kern_w_t(k, k->type, r); }
static inline double kern_dwr(const kern *k, double r) { return kern_dwr_t(k, k->type, r); }
/* W'(r) */
static inline double kern_dw(const kern *k, double r) { return kern_dwr(k, r) * r; }

#endif
