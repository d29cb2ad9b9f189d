/* kern: SPH smoothing kernels with compact support R = 2h (cubic B-spline, Wendland C2).
 *
 * kern_w(k, r) is W(r); kern_dwr(k, r) is W'(r)/r, so that grad_i W_ij = kern_dwr * (x_i - x_j).
 * Both return 0 for r >= R. kern_wq_f and kern_dwrq_f are the same kernels in float32 for the
 * pair loop, in q = r/h and without the normalisation. One enum (kern_type) names the kernels
 * everywhere: the case file's [numerics] kernel holds one. The functions are static inline:
 * the solver's pair loop calls them with a constant kernel type so that the compiler drops the
 * other branch. */
#ifndef SPATE_KERNEL_H
#define SPATE_KERNEL_H

#include <math.h>

enum kern_type { KERN_CUBIC = 0, KERN_WENDLAND = 1 };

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

/* W(r) for a kernel of the given type (pass a constant for specialisation). */
static inline double kern_w_t(const kern *k, int type, double r) {
    double q = r * k->inv_h;
    if (q >= 2) return 0;
    if (type == KERN_CUBIC) {
        if (q < 1) return k->sigma * (1 - 1.5 * q * q + 0.75 * q * q * q);
        double a = 2 - q;
        return k->sigma * 0.25 * a * a * a;
    }
    double a = 1 - 0.5 * q, a2 = a * a;
    return k->sigma * a2 * a2 * (2 * q + 1);
}

/* W'(r)/r (<= 0), finite at r = 0. */
static inline double kern_dwr_t(const kern *k, int type, double r) {
    double q = r * k->inv_h;
    if (q >= 2) return 0;
    double s = k->sigma * k->inv_h * k->inv_h;
    if (type == KERN_CUBIC) {
        if (q < 1) return s * (-3 + 2.25 * q);
        double a = 2 - q;
        return q > 0 ? -s * 0.75 * a * a / q : 0;
    }
    double a = 1 - 0.5 * q;
    return -5 * s * a * a * a;
}

/* The float32 forms of the same kernels for the pair loop's vector lanes, without branches:
 * W(q) / sigma (0 <= q), the cubic B-spline written as 1/4 (2-q)^3_+ - (1-q)^3_+ (the same
 * polynomial as kern_w_t's two pieces) */
static inline __attribute__((always_inline)) float kern_wq_f(const int kt, float q) {
    if (kt == KERN_CUBIC) {
        float a = 2 - q, b = 1 - q;
        a = a > 0 ? a : 0;
        b = b > 0 ? b : 0;
        return 0.25f * a * a * a - b * b * b;
    }
    float a = 1 - 0.5f * q;
    a = a > 0 ? a : 0;
    float a2 = a * a;
    return a2 * a2 * (2 * q + 1);
}

/* (W'/r) h^2 / sigma without branches, from q and h/r (finite at r = 0, where it multiplies a
 * zero offset) */
static inline __attribute__((always_inline)) float kern_dwrq_f(const int kt, float q, float hr) {
    if (kt == KERN_CUBIC) {
        float a = 2 - q;
        a = a > 0 ? a : 0;
        float inner = -3 + 2.25f * q, outer = -0.75f * a * a * hr;
        return q < 1 ? inner : outer;
    }
    float a = 1 - 0.5f * q;
    a = a > 0 ? a : 0;
    return -5 * a * a * a;
}

static inline double kern_w(const kern *k, double r) { return kern_w_t(k, k->type, r); }
static inline double kern_dwr(const kern *k, double r) { return kern_dwr_t(k, k->type, r); }
/* W'(r) */
static inline double kern_dw(const kern *k, double r) { return kern_dwr(k, r) * r; }

#endif
