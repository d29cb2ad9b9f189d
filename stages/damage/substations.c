/* substations: SPHERA's electrical-substation flooding model (see damage.h and
 * docs/notes/sphera-chain.md, "Electrical-substation flooding model"). */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "damage.h"

const char *const dmg_sub_type_names[3] = {"HV", "MV", "LV"};

void dmg_sub_model_from_case(const case_damage *d, dmg_sub_model *m) {
    m->pos_full = d->pos_full;
    m->pos_slope = d->pos_slope;
    m->eos_threshold = d->eos_threshold;
    m->restoration_s = d->restoration_h * 3600;
    for (int k = 0; k < 3; k++) m->value[k] = d->value[k];
}

int dmg_sub_type(const char *s) {
    while (isspace((unsigned char)*s)) s++;
    size_t n = strlen(s);
    while (n && isspace((unsigned char)s[n - 1])) n--;
    for (int k = 0; k < 3; k++)
        if (n == 2 && strncasecmp(s, dmg_sub_type_names[k], 2) == 0) return k;
    char *end;
    double v = strtod(s, &end); /* SPHERA's 1, 2, 3 (an integer or real attribute) */
    if (n && end == s + n && (v == 1 || v == 2 || v == 3)) return (int)v - 1;
    return -1;
}

double dmg_pos(const dmg_sub_model *m, double y) {
    if (!(y > 0)) return 0;
    if (y >= m->pos_full) return 1;
    double p = m->pos_slope * y;
    return p > 1 ? 1 : p;
}

/* HAZUS-MH substation points fitted by a 6th-degree polynomial without constant term
 * (SPHERA electrical_substations.f90), y in m. Horner form. */
double dmg_vu_poly(double y) {
    static const double a = -1.22877e-6, b = 1.92478e-5, c = 8.4216e-6, d = -0.00119121,
                        e = 0.00390726, f = 0.0170243;
    return ((((((a * y + b) * y + c) * y + d) * y + e) * y + f) * y);
}

double dmg_vu(double ymax) {
    if (!(ymax > 0)) return 0;
    if (ymax >= 10) return 0.15;
    return dmg_vu_poly(ymax);
}

/* dt that time k stands for (see dmg_sub_series). */
static double dmg_dt(const double *t, size_t nt, size_t k) {
    if (nt < 2) return 0;
    return k == 0 ? t[1] - t[0] : t[k] - t[k - 1];
}

void dmg_sub_series(const dmg_sub_model *m, double value, const double *t, const double *y,
                    size_t nt, double *ymax, double *pos, int *eos, double *eot, double *vu,
                    double *damage, dmg_sub_result *r) {
    memset(r, 0, sizeof *r);
    r->t_ymax = r->out_from = r->restored = NAN;
    double ym = 0, sum = 0, last = NAN; /* last: time of the latest POS > threshold */
    int prev = 0;
    /* The window sum of max(POS_i - threshold, 0) over t_i in [t_k - R, t_k] is > 0 exactly
     * when the latest exceedance is within R of t_k, so one pass with `last` suffices. */
    for (size_t k = 0; k < nt; k++) {
        double yk = isnan(y[k]) ? 0 : y[k];
        if (yk > ym) {
            ym = yk;
            r->t_ymax = t[k];
        }
        double p = dmg_pos(m, yk);
        if (p - m->eos_threshold > 0) last = t[k];
        int e = !isnan(last) && t[k] - last <= m->restoration_s * (1 + 1e-12);
        if (e) {
            sum += dmg_dt(t, nt, k);
            if (!prev) r->outages++;
            if (isnan(r->out_from)) r->out_from = t[k];
        }
        prev = e;
        double v = dmg_vu(ym);
        if (ymax) ymax[k] = ym;
        if (pos) pos[k] = p;
        if (eos) eos[k] = e;
        if (eot) eot[k] = sum;
        if (vu) vu[k] = v;
        if (damage) damage[k] = v * value;
    }
    r->ymax = ym;
    r->vu = dmg_vu(ym);
    r->damage = r->vu * value;
    r->eot = sum;
    r->out_at_end = prev;
    if (!isnan(last) && !isnan(r->out_from)) r->restored = last + m->restoration_s;
}
