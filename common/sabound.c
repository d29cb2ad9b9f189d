#include "sabound.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "simd.h"

#define SAB_STACK_FACES 256
#define SAB_EDGE_NT 10 /* terms per node of the edge tables (sab_edge_lookup) */

/* ---------------------------------------------------------------- small vector helpers */

static inline double sab_dot(const double *a, const double *b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void sab_cross(const double *a, const double *b, double *c) {
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* symmetric tensor += w a (x) b + w b (x) a over 2 (a == b gives w a (x) a) */
static inline void sab_sym_add(double *m, double w, const double *a) {
    m[0] += w * a[0] * a[0];
    m[1] += w * a[1] * a[1];
    m[2] += w * a[2] * a[2];
    m[3] += w * a[0] * a[1];
    m[4] += w * a[0] * a[2];
    m[5] += w * a[1] * a[2];
}

/* symmetric tensor += w (a (x) b + b (x) a) */
static inline void sab_sym_add2(double *m, double w, const double *a, const double *b) {
    m[0] += 2 * w * a[0] * b[0];
    m[1] += 2 * w * a[1] * b[1];
    m[2] += 2 * w * a[2] * b[2];
    m[3] += w * (a[0] * b[1] + b[0] * a[1]);
    m[4] += w * (a[0] * b[2] + b[0] * a[2]);
    m[5] += w * (a[1] * b[2] + b[1] * a[2]);
}

/* ---------------------------------------------------------------- radial primitives */

/* f(s) s^(d-1) for the five radial functions, evaluated at s */
static void sab_radial(const kern *k, double s, double out[5]) {
    double pw = k->dim == 2 ? s : s * s;
    double w = kern_w(k, s), dwr = kern_dwr(k, s);
    out[0] = w * pw;            /* W */
    out[1] = dwr * s * pw;      /* W' */
    out[2] = dwr * s * s * pw;  /* W' s */
    out[3] = dwr * pw;          /* W'/s */
    out[4] = w * s * pw;        /* W s */
}

/* G(t) = int_t^R f(s) s^(d-1) ds sampled at t_i = i dtab, integrated from R downwards with
 * Simpson's rule on 8 sub-intervals per sample interval. */
static void sab_build_radial(sab_ctx *c) {
    const kern *k = &c->k;
    double *g[5] = {c->gw, c->gd, c->gm, c->gl, c->gp};
    double acc[5] = {0, 0, 0, 0, 0};
    int n = c->ntab, sub = 8;
    for (int j = 0; j < 5; j++) g[j][n] = 0;
    for (int i = n - 1; i >= 0; i--) {
        double a = i * c->dtab, hstep = c->dtab / sub;
        for (int m = 0; m < sub; m++) {
            double s0 = a + m * hstep, f0[5], f1[5], f2[5];
            sab_radial(k, s0, f0);
            sab_radial(k, s0 + 0.5 * hstep, f1);
            sab_radial(k, s0 + hstep, f2);
            for (int j = 0; j < 5; j++) acc[j] += hstep / 6 * (f0[j] + 4 * f1[j] + f2[j]);
        }
        for (int j = 0; j < 5; j++) g[j][i] = acc[j];
    }
}

static inline double sab_lookup(const double *tab, double dt, int n, double t) {
    double u = t / dt;
    if (u <= 0) return tab[0];
    if (u >= n) return 0;
    int i = (int)u;
    double f = u - i;
    return tab[i] + f * (tab[i + 1] - tab[i]);
}

/* ---------------------------------------------------------------- plane tables */

/* Integrals for one plane at distance d (normal n towards the particle), by a fine quadrature
 * of the direction cosine mu = e . n over the directions that reach the wall (mu < -d/R). */
static void sab_plane_integrals(const sab_ctx *c, double d, double out[6]) {
    int n = 4000;
    double R = c->k.R;
    memset(out, 0, 6 * sizeof(double));
    if (d >= R) return;
    if (c->dim == 3) {
        /* axisymmetric about n: integrate over mu in [-1, -d/R], phi gives 2 pi */
        double mu0 = -1, mu1 = -d / R, dmu = (mu1 - mu0) / n;
        for (int i = 0; i < n; i++) {
            double mu = mu0 + (i + 0.5) * dmu, t = d / -mu;
            double w = 2 * M_PI * dmu;
            out[0] += w * sab_lookup(c->gw, c->dtab, c->ntab, t);
            out[1] += w * sab_lookup(c->gd, c->dtab, c->ntab, t) * mu;
            double gm = sab_lookup(c->gm, c->dtab, c->ntab, t);
            out[2] += w * gm * mu * mu;
            out[3] += w * gm * (1 - mu * mu) * 0.5;
            out[4] += w * sab_lookup(c->gl, c->dtab, c->ntab, t);
            out[5] += w * sab_lookup(c->gp, c->dtab, c->ntab, t) * mu;
        }
    } else {
        /* angle theta from n in [acos(-d/R), pi], both sides */
        double th0 = acos(-d / R), dth = (M_PI - th0) / n;
        for (int i = 0; i < n; i++) {
            double th = th0 + (i + 0.5) * dth, mu = cos(th), st = sin(th), t = d / -mu;
            double w = 2 * dth;
            out[0] += w * sab_lookup(c->gw, c->dtab, c->ntab, t);
            out[1] += w * sab_lookup(c->gd, c->dtab, c->ntab, t) * mu;
            double gm = sab_lookup(c->gm, c->dtab, c->ntab, t);
            out[2] += w * gm * mu * mu;
            out[3] += w * gm * st * st;
            out[4] += w * sab_lookup(c->gl, c->dtab, c->ntab, t);
            out[5] += w * sab_lookup(c->gp, c->dtab, c->ntab, t) * mu;
        }
    }
}

static void sab_build_planes(sab_ctx *c) {
    double *tab[6] = {c->pg, c->pf, c->pma, c->pmb, c->pl, c->ppm};
#pragma omp parallel for schedule(static)
    for (int i = 0; i <= c->nplane; i++) {
        double out[6];
        sab_plane_integrals(c, i * c->dplane, out);
        for (int j = 0; j < 6; j++) tab[j][i] = out[j];
    }
}

/* ---------------------------------------------------------------- ray set */

/* Gauss-Legendre nodes and weights on [-1, 1] (Newton iteration on P_n). */
static void sab_gauss_legendre(int n, double *x, double *w) {
    for (int i = 0; i < n; i++) {
        double z = cos(M_PI * (i + 0.75) / (n + 0.5)), pp = 1;
        for (int it = 0; it < 100; it++) {
            double p1 = 1, p2 = 0;
            for (int j = 1; j <= n; j++) {
                double p3 = p2;
                p2 = p1;
                p1 = ((2 * j - 1) * z * p2 - (j - 1) * p3) / j;
            }
            pp = n * (z * p1 - p2) / (z * z - 1);
            double dz = p1 / pp;
            z -= dz;
            if (fabs(dz) < 1e-15) break;
        }
        x[i] = z;
        w[i] = 2 / ((1 - z * z) * pp * pp);
    }
}

static int sab_build_rays(sab_ctx *c, int hint) {
    if (c->dim == 2) {
        int n = hint > 0 ? hint : 96;
        c->nray = n;
        c->dir = calloc((size_t)n * 3, sizeof(double));
        c->wt = calloc((size_t)n, sizeof(double));
        if (!c->dir || !c->wt) return -1;
        for (int i = 0; i < n; i++) {
            /* half-step offset: no ray runs exactly along an axis or a 45-degree diagonal */
            double th = (i + 0.5) * 2 * M_PI / n;
            c->dir[3 * i] = cos(th);
            c->dir[3 * i + 1] = sin(th);
            c->wt[i] = 2 * M_PI / n;
        }
        return 0;
    }
    int nmu = hint > 0 ? hint : 16, nphi = 2 * nmu;
    c->nray = nmu * nphi;
    c->dir = calloc((size_t)c->nray * 3, sizeof(double));
    c->wt = calloc((size_t)c->nray, sizeof(double));
    double *mu = malloc(nmu * sizeof(double)), *wmu = malloc(nmu * sizeof(double));
    if (!c->dir || !c->wt || !mu || !wmu) {
        free(mu);
        free(wmu);
        return -1;
    }
    sab_gauss_legendre(nmu, mu, wmu);
    for (int i = 0; i < nmu; i++)
        for (int j = 0; j < nphi; j++) {
            int r = i * nphi + j;
            double ph = (j + 0.5) * 2 * M_PI / nphi + 0.1234 * i, st = sqrt(1 - mu[i] * mu[i]);
            c->dir[3 * r] = st * cos(ph);
            c->dir[3 * r + 1] = st * sin(ph);
            c->dir[3 * r + 2] = mu[i];
            c->wt[r] = wmu[i] * 2 * M_PI / nphi;
        }
    free(mu);
    free(wmu);
    return 0;
}

/* ---------------------------------------------------------------- edge tables */

/* A face whose chord disc (the support's section by its plane, radius rho = sqrt(R^2 - d^2)
 * about the foot of the particle) is cut by one edge line, at signed in-plane distance o from
 * the foot (o > 0: the foot inside): its rays are those that reach the plane within R on the
 * inner side of that line. In the frame of the face (n the normal towards the particle, m the
 * edge's in-plane normal towards the inside, l = n x m) a ray at angle alpha from -n and at
 * azimuth phi from m hits at in-plane distance r = d tan(alpha) and is inside where
 * o + r cos(phi) >= 0, so the azimuthal integrals are closed forms and only alpha is
 * integrated. The tables hold the ten terms of sab_edge_lookup on a grid of the edge line's
 * distance from the particle, D = sqrt(d^2 + o^2) < R (the line cuts the disc where D < R), and
 * its angle beta = atan2(o, d) in [-pi/2, pi/2]: in (d, o) the terms turn into a step across
 * o = 0 as d goes to 0, in (D, beta) they stay smooth (at D = 0 they are the dihedral wedge's,
 * a function of beta). By the mirror symmetry across the (n, m) plane, nothing points along l
 * except mg's l l part. */
#define SAB_EDGE_ND 128 /* intervals in D on [0, R] */
#define SAB_EDGE_NU 128 /* intervals in beta on [-pi/2, pi/2] */
#define SAB_EDGE_GL 24 /* Gauss-Legendre points per piece of the alpha integral */

/* the azimuthal moments at alpha (3D: of the interval |phi| <= phi*; 2D: the two sides):
 * mo[0] = int 1, mo[1] = int cos(phi), mo[2] = int cos^2, mo[3] = int sin^2 */
static void sab_edge_moments(int dim, double o, double r, double mo[4]) {
    if (dim == 2) {
        double in_p = o + r >= 0, in_m = o - r >= 0; /* the sides phi = 0 and phi = pi */
        mo[0] = in_p + in_m;
        mo[1] = in_p - in_m;
        mo[2] = mo[0];
        mo[3] = 0;
        return;
    }
    double ph = r <= fabs(o) ? (o >= 0 ? M_PI : 0) : acos(fmax(-1, fmin(1, -o / r)));
    double sp = sin(ph), cp = cos(ph);
    mo[0] = 2 * ph;
    mo[1] = 2 * sp;
    mo[2] = ph + sp * cp;
    mo[3] = ph - sp * cp;
}

/* adds w times the integrand at alpha to out[10] (the order of sab_edge_lookup) */
static void sab_edge_integrand(const sab_ctx *c, double d, double o, double alpha, double w,
                               double out[SAB_EDGE_NT]) {
    double ca = cos(alpha), sa = sin(alpha), t = d / ca, mo[4];
    sab_edge_moments(c->dim, o, d * tan(alpha), mo);
    w *= c->dim == 3 ? sa : 1; /* the solid angle's sin(alpha) */
    double gw = sab_lookup(c->gw, c->dtab, c->ntab, t), gd = sab_lookup(c->gd, c->dtab, c->ntab, t);
    double gm = sab_lookup(c->gm, c->dtab, c->ntab, t), gl = sab_lookup(c->gl, c->dtab, c->ntab, t);
    double gp = sab_lookup(c->gp, c->dtab, c->ntab, t);
    out[0] += w * gw * mo[0];
    out[1] += w * gd * -ca * mo[0];
    out[2] += w * gd * sa * mo[1];
    out[3] += w * gp * -ca * mo[0];
    out[4] += w * gp * sa * mo[1];
    out[5] += w * gm * ca * ca * mo[0];
    out[6] += w * gm * sa * sa * mo[2];
    out[7] += w * gm * sa * sa * mo[3];
    out[8] += w * gm * -ca * sa * mo[1];
    out[9] += w * gl * mo[0];
}

/* the ten integrals at (d, o): alpha on [0, alpha_R] (cos alpha_R = d / R), split where the
 * hit circle r = d tan(alpha) reaches the edge line (alpha_c); beyond it the azimuthal
 * interval shrinks like a square root, taken out by alpha = alpha_c + (alpha_R - alpha_c) s^2 */
static void sab_edge_integrals(const sab_ctx *c, double d, double o, const double *gx,
                               const double *gwt, double out[SAB_EDGE_NT]) {
    memset(out, 0, SAB_EDGE_NT * sizeof(double));
    double R = c->k.R;
    if (d >= R) return;
    double aR = acos(d / R), ac = d > 0 ? atan(fabs(o) / d) : M_PI / 2;
    if (ac > aR) ac = aR;
    for (int g = 0; g < SAB_EDGE_GL; g++) {
        double s = 0.5 * (gx[g] + 1), ws = 0.5 * gwt[g];
        if (ac > 0) sab_edge_integrand(c, d, o, ac * s, ws * ac, out);
        if (aR > ac) {
            double span = aR - ac;
            sab_edge_integrand(c, d, o, ac + span * s * s, ws * 2 * span * s, out);
        }
    }
}

static int sab_build_edges(sab_ctx *c) {
    double gx[SAB_EDGE_GL], gwt[SAB_EDGE_GL], R = c->k.R;
    size_t n = (size_t)(SAB_EDGE_ND + 1) * (SAB_EDGE_NU + 1) * SAB_EDGE_NT;
    if (!(c->et = malloc(n * sizeof(double)))) return -1;
    sab_gauss_legendre(SAB_EDGE_GL, gx, gwt);
#pragma omp parallel for schedule(dynamic, 4)
    for (int i = 0; i <= SAB_EDGE_ND; i++) {
        double D = R * (i > 0 ? (double)i / SAB_EDGE_ND : 1e-9); /* D -> 0: the wedge's limit */
        for (int j = 0; j <= SAB_EDGE_NU; j++) {
            double beta = M_PI * ((double)j / SAB_EDGE_NU - 0.5);
            sab_edge_integrals(c, D * cos(beta), D * sin(beta), gx, gwt,
                               c->et + ((size_t)i * (SAB_EDGE_NU + 1) + j) * SAB_EDGE_NT);
        }
    }
    return 0;
}

/* The ten edge terms at plane distance d and edge offset o (|o| < rho), bilinear in
 * (D, beta): gamma, gv.n, gv.m, pm.n, pm.m, mg n n, m m, l l, n m, lambda. */
static void sab_edge_lookup(const sab_ctx *c, double d, double o, double v[SAB_EDGE_NT]) {
    double x = sqrt(d * d + o * o) / c->k.R * SAB_EDGE_ND; /* >= 0 */
    double y = (atan2(o, d) / M_PI + 0.5) * SAB_EDGE_NU;
    y = y < 0 ? 0 : y > SAB_EDGE_NU ? SAB_EDGE_NU : y;
    int i = (int)x, j = (int)y;
    i = i > SAB_EDGE_ND - 1 ? SAB_EDGE_ND - 1 : i;
    j = j > SAB_EDGE_NU - 1 ? SAB_EDGE_NU - 1 : j;
    double fx = x - i, fy = y - j;
    fx = fx > 1 ? 1 : fx;
    const double *a = c->et + ((size_t)i * (SAB_EDGE_NU + 1) + j) * SAB_EDGE_NT;
    const double *b = a + (SAB_EDGE_NU + 1) * SAB_EDGE_NT;
    for (int k = 0; k < SAB_EDGE_NT; k++) {
        double lo = a[k] + fy * (a[k + SAB_EDGE_NT] - a[k]);
        double hi = b[k] + fy * (b[k + SAB_EDGE_NT] - b[k]);
        v[k] = lo + fx * (hi - lo);
    }
}

int sab_init(sab_ctx *c, const kern *k, int nray_hint) {
    memset(c, 0, sizeof *c);
    c->dim = k->dim;
    c->k = *k;
    c->ntab = 2048;
    c->dtab = k->R / c->ntab;
    c->nplane = 1024;
    c->dplane = k->R / c->nplane;
    double **r[5] = {&c->gw, &c->gd, &c->gm, &c->gl, &c->gp};
    for (int j = 0; j < 5; j++)
        if (!(*r[j] = calloc(c->ntab + 1, sizeof(double)))) return -1;
    double **p[6] = {&c->pg, &c->pf, &c->pma, &c->pmb, &c->pl, &c->ppm};
    for (int j = 0; j < 6; j++)
        if (!(*p[j] = calloc(c->nplane + 1, sizeof(double)))) return -1;
    if (sab_build_rays(c, nray_hint)) return -1;
    sab_build_radial(c);
    if (!(c->g5 = malloc(5 * (c->ntab + 1) * sizeof(double)))) return -1;
    for (int i = 0; i <= c->ntab; i++) {
        c->g5[5 * i] = c->gw[i];
        c->g5[5 * i + 1] = c->gd[i];
        c->g5[5 * i + 2] = c->gm[i];
        c->g5[5 * i + 3] = c->gl[i];
        c->g5[5 * i + 4] = c->gp[i];
    }
    sab_build_planes(c);
    if (sab_build_edges(c)) return -1;
    for (int a = 0; a < 3; a++) { /* by component: the vector hit test's loads */
        if (!(c->rdir[a] = malloc((size_t)c->nray * sizeof(double)))) return -1;
        for (int r = 0; r < c->nray; r++) c->rdir[a][r] = c->dir[3 * r + a];
    }
    for (int k = 0; k < 16; k++) {
        c->ring[2 * k] = cos(2 * M_PI * k / 16);
        c->ring[2 * k + 1] = sin(2 * M_PI * k / 16);
    }
    return 0;
}

void sab_free(sab_ctx *c) {
    free(c->dir);
    free(c->wt);
    for (int a = 0; a < 3; a++) free(c->rdir[a]);
    free(c->gw);
    free(c->gd);
    free(c->gm);
    free(c->gl);
    free(c->gp);
    free(c->g5);
    free(c->et);
    free(c->pg);
    free(c->pf);
    free(c->pma);
    free(c->pmb);
    free(c->pl);
    free(c->ppm);
    free(c->fv);
    free(c->fs);
    free(c->fe);
    free(c->fnv);
    free(c->fn);
    free(c->fvel);
    free(c->fslip);
    memset(c, 0, sizeof *c);
}

/* ---------------------------------------------------------------- faces */

/* Face f's edge half-planes (3D, a convex polygon): unit in-plane normals pointing inside, so
 * that m . p - off is the signed in-plane distance of p (or of its foot on the plane) from the
 * edge line. The offsets give way by 1e-12 of the face's size, so a point on an edge shared by
 * two faces is inside both rather than, by rounding, inside neither. */
static void sab_set_edges(sab_ctx *c, size_t f) {
    const double *v = c->fv + 12 * f, *n = c->fn + 3 * f, *sp = c->fs + 4 * f;
    double *fe = c->fe + 16 * f, tol = 1e-12 * sqrt(sp[3]);
    int nv = c->fnv[f];
    for (int j = 0; j < 4; j++) {
        double *m = fe + 4 * j;
        if (j >= nv) { /* unused slot: always inside */
            m[0] = m[1] = m[2] = 0;
            m[3] = -1;
            continue;
        }
        const double *a = v + 3 * j, *b = v + 3 * ((j + 1) % nv);
        double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        sab_cross(n, e, m);
        double l = sqrt(sab_dot(m, m));
        for (int i = 0; i < 3; i++) m[i] /= l;
        /* the vertex order about n is arbitrary: the centre must be inside */
        double sg = sab_dot(m, sp) - sab_dot(m, a) < 0 ? -1 : 1;
        for (int i = 0; i < 3; i++) m[i] *= sg;
        m[3] = sab_dot(m, a) - tol;
    }
}

int sab_set_faces(sab_ctx *c, const boundary_set *b) {
    size_t nf = b->nf;
    c->nf = nf;
    c->fv = calloc(nf * 12 + 1, sizeof(double));
    c->fnv = calloc(nf + 1, sizeof(int));
    c->fn = calloc(nf * 3 + 1, sizeof(double));
    c->fvel = calloc(nf * 3 + 1, sizeof(double));
    c->fslip = calloc(nf + 1, 1);
    c->fs = calloc(nf * 4 + 1, sizeof(double));
    c->fe = calloc(nf * 16 + 1, sizeof(double));
    if (!c->fv || !c->fnv || !c->fn || !c->fvel || !c->fslip || !c->fs || !c->fe) return -1;
    for (size_t f = 0; f < nf; f++) {
        int nv = 0;
        for (int j = 0; j < 4; j++) {
            int32_t vi = b->face[4 * f + j];
            if (vi < 0) break;
            memcpy(c->fv + 12 * f + 3 * j, b->vert + 3 * vi, 3 * sizeof(double));
            nv++;
        }
        c->fnv[f] = nv;
        double *v = c->fv + 12 * f, *n = c->fn + 3 * f, len;
        if (c->dim == 2) {
            double ex = v[3] - v[0], ey = v[4] - v[1];
            len = hypot(ex, ey);
            n[0] = -ey / (len > 0 ? len : 1);
            n[1] = ex / (len > 0 ? len : 1);
        } else {
            double e1[3], e2[3];
            for (int a = 0; a < 3; a++) {
                e1[a] = v[3 + a] - v[a];
                e2[a] = v[6 + a] - v[a];
            }
            sab_cross(e1, e2, n);
            len = sqrt(sab_dot(n, n));
            for (int a = 0; a < 3; a++) n[a] /= len > 0 ? len : 1;
        }
        if (!(len > 0)) {
            log_error("boundary face %zu is degenerate (zero length or area)", f);
            return -1;
        }
        memcpy(c->fvel + 3 * f, b->vel + 3 * f, 3 * sizeof(double));
        c->fslip[f] = b->slip[f];
        double *sp = c->fs + 4 * f;
        for (int j = 0; j < nv; j++)
            for (int a = 0; a < 3; a++) sp[a] += v[3 * j + a] / nv;
        for (int j = 0; j < nv; j++) {
            double d2 = 0;
            for (int a = 0; a < 3; a++) d2 += (v[3 * j + a] - sp[a]) * (v[3 * j + a] - sp[a]);
            sp[3] = fmax(sp[3], d2 * (1 + 1e-12));
        }
        if (c->dim == 3) sab_set_edges(c, f);
    }
    return 0;
}

/* Is p outside face f's bounding sphere (so outside the face)? A cheap test before the exact
 * ones. */
static inline int sab_outside_sphere(const sab_ctx *c, size_t f, const double *p, double grow) {
    const double *sp = c->fs + 4 * f;
    double d2 = (p[0] - sp[0]) * (p[0] - sp[0]) + (p[1] - sp[1]) * (p[1] - sp[1]) +
                (p[2] - sp[2]) * (p[2] - sp[2]);
    double r = sqrt(sp[3]) + grow;
    return d2 > r * r;
}

/* closest point on segment [a, b] to x */
static void sab_closest_on_segment(const double *a, const double *b, const double *x,
                                   double *out) {
    double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double ax[3] = {x[0] - a[0], x[1] - a[1], x[2] - a[2]};
    double l2 = sab_dot(ab, ab), u = l2 > 0 ? sab_dot(ax, ab) / l2 : 0;
    if (u < 0) u = 0;
    if (u > 1) u = 1;
    for (int i = 0; i < 3; i++) out[i] = a[i] + u * ab[i];
}

/* Distance from the projection of x on the face plane to the polygon's edges (>= 0 inside,
 * < 0 outside). 2D: distance of the foot point to the nearer segment end. */
static double sab_foot_margin(const sab_ctx *c, size_t f, const double *x) {
    if (c->dim == 2) {
        const double *v = c->fv + 12 * f;
        double ab[2] = {v[3] - v[0], v[4] - v[1]}, l = hypot(ab[0], ab[1]);
        double u = ((x[0] - v[0]) * ab[0] + (x[1] - v[1]) * ab[1]) / l;
        return fmin(u, l - u);
    }
    const double *fe = c->fe + 16 * f;
    double m = INFINITY;
    for (int j = 0; j < c->fnv[f]; j++) m = fmin(m, sab_dot(fe + 4 * j, x) - fe[4 * j + 3]);
    return m;
}

void sab_face_closest(const sab_ctx *c, size_t f, const double x[3], double cp[3]) {
    const double *v = c->fv + 12 * f, *n = c->fn + 3 * f;
    if (c->dim == 2) {
        sab_closest_on_segment(v, v + 3, x, cp);
    } else {
        /* the foot, if it is inside every edge; else the nearest point lies on an edge whose
         * line the foot is outside of (the polygon is convex), so only those are searched */
        const double *fe = c->fe + 16 * f;
        int nv = c->fnv[f], outside = 0;
        double best = INFINITY;
        for (int j = 0; j < nv; j++) {
            if (sab_dot(fe + 4 * j, x) - fe[4 * j + 3] >= 0) continue;
            double q[3];
            sab_closest_on_segment(v + 3 * j, v + 3 * ((j + 1) % nv), x, q);
            double d2 = (x[0] - q[0]) * (x[0] - q[0]) + (x[1] - q[1]) * (x[1] - q[1]) +
                        (x[2] - q[2]) * (x[2] - q[2]);
            outside = 1;
            if (d2 < best) {
                best = d2;
                memcpy(cp, q, 3 * sizeof *cp);
            }
        }
        if (!outside) {
            double s = (x[0] - v[0]) * n[0] + (x[1] - v[1]) * n[1] + (x[2] - v[2]) * n[2];
            for (int i = 0; i < 3; i++) cp[i] = x[i] - s * n[i];
        }
    }
}

double sab_face_distance(const sab_ctx *c, size_t f, const double x[3], double n_out[3]) {
    const double *n = c->fn + 3 * f;
    double cp[3];
    sab_face_closest(c, f, x, cp);
    double r[3] = {x[0] - cp[0], x[1] - cp[1], x[2] - cp[2]};
    double d = sqrt(sab_dot(r, r));
    /* the fluid side is the particle's side of the face plane */
    double s = sab_dot(r, n);
    double sg = s >= 0 ? 1 : -1;
    for (int i = 0; i < 3; i++) n_out[i] = sg * n[i];
    return d;
}

/* Is the point p of face f's plane inside the face? (2D: within the segment, half-open) */
static inline int sab_in_face(const sab_ctx *c, size_t f, const double *p) {
    const double *v = c->fv + 12 * f;
    if (c->dim == 2) {
        double sx = v[3] - v[0], sy = v[4] - v[1];
        double u = ((p[0] - v[0]) * sx + (p[1] - v[1]) * sy) / (sx * sx + sy * sy);
        return u >= 0 && u < 1;
    }
    const double *fe = c->fe + 16 * f;
    for (int j = 0; j < 4; j++)
        if (sab_dot(fe + 4 * j, p) < fe[4 * j + 3]) return 0;
    return 1;
}

/* Ray x0 + t e, 0 < t < tmax, against face f: returns t or -1. */
static double sab_ray_face(const sab_ctx *c, size_t f, const double *x0, const double *e,
                           double tmax) {
    const double *v = c->fv + 12 * f, *n = c->fn + 3 * f;
    double den = sab_dot(n, e);
    if (fabs(den) < 1e-300) return -1;
    double t = ((v[0] - x0[0]) * n[0] + (v[1] - x0[1]) * n[1] + (v[2] - x0[2]) * n[2]) / den;
    if (!(t > 0 && t < tmax)) return -1;
    double p[3] = {x0[0] + t * e[0], x0[1] + t * e[1], x0[2] + t * e[2]};
    return sab_in_face(c, f, p) ? t : -1;
}

int sab_segment_crosses(const sab_ctx *c, size_t f, const double a[3], const double b[3],
                        double *frac) {
    double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double l = sqrt(sab_dot(e, e));
    if (!(l > 0)) return 0;
    for (int i = 0; i < 3; i++) e[i] /= l;
    double t = sab_ray_face(c, f, a, e, l);
    if (t < 0) return 0;
    if (frac) *frac = t / l;
    return 1;
}

/* ---------------------------------------------------------------- the integrals */

/* Adds one plane's integrals at distance d (n its unit normal towards the particle) to gamma,
 * gv, pm and mg; *F and *lam get its gv . n and lambda for the face's own terms. */
static void sab_add_plane_integrals(const sab_ctx *c, double d, const double *n, sab_terms *t,
                                    double *F, double *lam) {
    double g = sab_lookup(c->pg, c->dplane, c->nplane, d);
    double ma = sab_lookup(c->pma, c->dplane, c->nplane, d);
    double mb = sab_lookup(c->pmb, c->dplane, c->nplane, d);
    double pm = sab_lookup(c->ppm, c->dplane, c->nplane, d);
    *F = sab_lookup(c->pf, c->dplane, c->nplane, d);
    *lam = sab_lookup(c->pl, c->dplane, c->nplane, d);
    t->gamma += g;
    for (int i = 0; i < 3; i++) {
        t->gv[i] += *F * n[i];
        t->pm[i] += pm * n[i];
    }
    /* mg = ma n n + mb (I - n n) (the identity restricted to the dimension) */
    double id[6] = {1, 1, c->dim == 3 ? 1 : 0, 0, 0, 0};
    for (int i = 0; i < 6; i++) t->mg[i] += mb * id[i];
    sab_sym_add(t->mg, ma - mb, n);
}

/* One plane's terms into t (zeroed by the caller): the particle's only wall. */
static void sab_terms_from_plane(const sab_ctx *c, double d, const double *n, const double *uw,
                                 int noslip, sab_terms *t) {
    double F, lam;
    sab_add_plane_integrals(c, d, n, t, &F, &lam);
    double un = sab_dot(n, uw);
    for (int i = 0; i < 3; i++) t->q[i] = F * n[i];
    t->qw = un * F;
    sab_sym_add(t->lan, lam, n);
    for (int i = 0; i < 3; i++) t->lanw[i] = lam * n[i] * un;
    if (noslip) {
        t->lno = lam;
        for (int i = 0; i < 3; i++) t->lnow[i] = lam * uw[i];
    } else {
        sab_sym_add(t->lfn, lam, n);
        for (int i = 0; i < 3; i++) t->lfnw[i] = lam * n[i] * un;
    }
}

/* The sweep sums, over the rays, the kernel integrals of each ray's outside interval [t_hit, R)
 * (the part of the support beyond the first face the ray meets). Terms that involve the face
 * (its normal, velocity and slip) are linear in two per-ray sums, w gd e and w gl, so those are
 * summed per face and the face's factors applied once per face (sab_sweep_face) rather than
 * once per ray: the same sums, a third of the arithmetic per ray. */
typedef struct {
    double gamma, gv0, gv1, gv2, pm0, pm1, pm2, mxx, myy, mzz, mxy, mxz, myz;
} sab_ray_sums;

/* one ray's interval: the radial primitives at t (interpolated in the interleaved table) times
 * the ray's weight, into the sums (kept in registers by the caller: no arrays) */
static inline __attribute__((always_inline)) void
sab_sweep_ray(const sab_ctx *c, const double *e, double w, double t, double *gface,
              sab_ray_sums *S) {
    double u = t / c->dtab;
    if (u >= c->ntab) return; /* at R by rounding: nothing beyond */
    if (u < 0) u = 0;
    int i = (int)u;
    double f = u - i;
    const double *a = c->g5 + 5 * i;
    double gw = a[0] + f * (a[5] - a[0]), gd = a[1] + f * (a[6] - a[1]);
    double gm = a[2] + f * (a[7] - a[2]), gl = a[3] + f * (a[8] - a[3]);
    double gp = a[4] + f * (a[9] - a[4]);
    double wd = w * gd, wp = w * gp, wm = w * gm;
    double k0 = wd * e[0], k1 = wd * e[1], k2 = wd * e[2];
    S->gamma += w * gw;
    S->gv0 += k0;
    S->gv1 += k1;
    S->gv2 += k2;
    gface[0] += k0;
    gface[1] += k1;
    gface[2] += k2;
    gface[3] += w * gl;
    S->pm0 += wp * e[0];
    S->pm1 += wp * e[1];
    S->pm2 += wp * e[2];
    S->mxx += wm * e[0] * e[0];
    S->myy += wm * e[1] * e[1];
    S->mzz += wm * e[2] * e[2];
    S->mxy += wm * e[0] * e[1];
    S->mxz += wm * e[0] * e[2];
    S->myz += wm * e[1] * e[2];
}

/* face f's share: gk = sum of w gd e and lam = sum of w gl over the rays that leave through it;
 * sd: the signed distance of its plane from the particle along its normal */
static void sab_sweep_face(const sab_ctx *c, size_t f, double sd, const double gk[3], double lam,
                           sab_terms *t) {
    const double *nf = c->fn + 3 * f, *uw = c->fvel + 3 * f;
    /* rays reach the plane only where e . nf has the sign of sd: n points to the particle */
    double sg = sd < 0 ? 1 : -1, n[3] = {sg * nf[0], sg * nf[1], sg * nf[2]};
    double ng = sab_dot(n, gk), un = sab_dot(n, uw);
    for (int i = 0; i < 3; i++) {
        t->q[i] += n[i] * ng;
        t->lanw[i] += lam * n[i] * un;
    }
    t->qw += un * ng;
    sab_sym_add(t->lan, lam, n);
    if (c->fslip[f]) {
        t->lno += lam;
        for (int i = 0; i < 3; i++) t->lnow[i] += lam * uw[i];
    } else {
        sab_sym_add(t->lfn, lam, n);
        for (int i = 0; i < 3; i++) t->lfnw[i] += lam * n[i] * un;
    }
}

/* A near face as the sweep sees it from x0: its plane's signed distance along its normal, the
 * edges whose lines cut the support's chord disc on that plane (the other edges hold the whole
 * disc inside, so a ray that reaches the plane within R passes them), each as the in-plane
 * distance o of x0's foot from the edge and the edge normal m (a hit at x0 + t e is inside the
 * edge where o + t (m . e) >= 0), and the face's ray sums (w gd e, w gl). */
typedef struct {
    double sd;
    double m[4][3], o[4];
    int nact;               /* edges that cut the disc; -1: the disc is wholly outside */
    double gsum[4];
} sab_near_face;

#define SAB_STACK_NEAR 64

static void sab_near_face_init(const sab_ctx *c, size_t f, const double *x0, sab_near_face *nf) {
    const double *v = c->fv + 12 * f, *n = c->fn + 3 * f;
    double R = c->k.R;
    memset(nf, 0, sizeof *nf);
    nf->sd = (v[0] - x0[0]) * n[0] + (v[1] - x0[1]) * n[1] + (v[2] - x0[2]) * n[2];
    if (c->dim == 2) { /* a segment: its two ends, as edges along it */
        double ab[3] = {v[3] - v[0], v[4] - v[1], 0}, l = hypot(ab[0], ab[1]);
        double u = ((x0[0] - v[0]) * ab[0] + (x0[1] - v[1]) * ab[1]) / l;
        double rho = sqrt(fmax(R * R - nf->sd * nf->sd, 0));
        double o[2] = {u, l - u};
        for (int k = 0; k < 2; k++) {
            if (o[k] <= -rho) nf->nact = -1;
            if (nf->nact < 0 || o[k] >= rho) continue;
            double sg = k == 0 ? 1 / l : -1 / l;
            nf->m[nf->nact][0] = sg * ab[0];
            nf->m[nf->nact][1] = sg * ab[1];
            nf->m[nf->nact][2] = 0;
            nf->o[nf->nact++] = o[k];
        }
        return;
    }
    double rho = sqrt(fmax(R * R - nf->sd * nf->sd, 0));
    const double *fe = c->fe + 16 * f;
    for (int k = 0; k < c->fnv[f]; k++) {
        double o = sab_dot(fe + 4 * k, x0) - fe[4 * k + 3];
        if (o <= -rho) {
            nf->nact = -1;
            return;
        }
        if (o >= rho) continue;
        memcpy(nf->m[nf->nact], fe + 4 * k, 3 * sizeof(double));
        nf->o[nf->nact++] = o;
    }
}

#define SAB_RAY_BLOCK 64

/* Face j's hits among the rays of a block: a vector loop, specialised (ne a constant after
 * inlining) for the number of edges it must test, since most swept faces have one or two. */
static inline __attribute__((always_inline)) void
sab_face_hits(const int ne, const double *restrict ex, const double *restrict ey,
              const double *restrict ez, int nb, const double *n, double sd,
              const double m[4][3], const double o[4], int32_t j, double *restrict tmin,
              int32_t *restrict jm) {
    const double nx = n[0], ny = n[1], nz = n[2], asd = fabs(sd);
    const double a0 = m[0][0], a1 = m[0][1], a2 = m[0][2], b0 = m[1][0], b1 = m[1][1],
                 b2 = m[1][2], c0 = m[2][0], c1 = m[2][1], c2 = m[2][2], d0 = m[3][0],
                 d1 = m[3][1], d2 = m[3][2], oa = o[0], ob = o[1], oc = o[2], od = o[3];
#pragma omp simd
    for (int r = 0; r < nb; r++) {
        double x = ex[r], y = ey[r], z = ez[r];
        double den = nx * x + ny * y + nz * z;
        double tc = sd / den;
        int in = (sd * den > 0) & (asd < tmin[r] * fabs(den));
        if (ne > 0) in &= oa + tc * (a0 * x + a1 * y + a2 * z) >= 0;
        if (ne > 1) in &= ob + tc * (b0 * x + b1 * y + b2 * z) >= 0;
        if (ne > 2) in &= oc + tc * (c0 * x + c1 * y + c2 * z) >= 0;
        if (ne > 3) in &= od + tc * (d0 * x + d1 * y + d2 * z) >= 0;
        tmin[r] = in ? tc : tmin[r];
        jm[r] = in ? j : jm[r];
    }
}

/* The first hits of the rays r0 .. r0 + nb - 1, face by face (vector loops over the rays):
 * tmin[] the distance (R: none), jm[] the near face (-1: none). A ray hits face j where
 * 0 < t = sd / (n . e) < tmin (tested without the division) and the hit point is inside the
 * face's active edges (o + t (m . e) >= 0). */
static inline __attribute__((always_inline)) void
sab_block_hits(const sab_ctx *c, const int32_t *near, const sab_near_face *nf, int nnear, int r0,
               int nb, double *restrict tmin, int32_t *restrict jm) {
    const double *ex = c->rdir[0] + r0, *ey = c->rdir[1] + r0, *ez = c->rdir[2] + r0;
    for (int r = 0; r < nb; r++) {
        tmin[r] = c->k.R;
        jm[r] = -1;
    }
    for (int j = 0; j < nnear; j++) {
        const double *n = c->fn + 3 * near[j], sd = nf[j].sd;
        const double(*m)[3] = nf[j].m;
        const double *o = nf[j].o;
        switch (nf[j].nact) {
        case -1: break; /* the chord disc is wholly outside the face */
        case 0: sab_face_hits(0, ex, ey, ez, nb, n, sd, m, o, j, tmin, jm); break;
        case 1: sab_face_hits(1, ex, ey, ez, nb, n, sd, m, o, j, tmin, jm); break;
        case 2: sab_face_hits(2, ex, ey, ez, nb, n, sd, m, o, j, tmin, jm); break;
        case 3: sab_face_hits(3, ex, ey, ez, nb, n, sd, m, o, j, tmin, jm); break;
        default: sab_face_hits(4, ex, ey, ez, nb, n, sd, m, o, j, tmin, jm); break;
        }
    }
}

/* The rays in blocks: the first hits by vector loops over the rays (sab_block_hits), then each
 * hit ray's integrals ray by ray (table lookups: as gathers in a vector loop they measured
 * slower). The order of the sums is the rays' order, as in a plain ray-by-ray sweep. */
SPATE_HOT static void sab_sweep_rays(const sab_ctx *c, const int32_t *near, sab_near_face *nf,
                                     int nnear, sab_ray_sums *out) {
    double tmin[SAB_RAY_BLOCK];
    int32_t jm[SAB_RAY_BLOCK];
    sab_ray_sums S = {0}; /* a local, so that the sums stay in registers */
    for (int r0 = 0; r0 < c->nray; r0 += SAB_RAY_BLOCK) {
        int nb = c->nray - r0 < SAB_RAY_BLOCK ? c->nray - r0 : SAB_RAY_BLOCK;
        sab_block_hits(c, near, nf, nnear, r0, nb, tmin, jm);
        for (int r = 0; r < nb; r++)
            if (jm[r] >= 0)
                sab_sweep_ray(c, c->dir + 3 * (r0 + r), c->wt[r0 + r], tmin[r], nf[jm[r]].gsum, &S);
    }
    *out = S;
}

/* Ray sweep over the near faces (prepared by sab_near_face_init): each ray's first hit ends
 * the fluid along it. */
static void sab_sweep(const sab_ctx *c, const int32_t *near, sab_near_face *nf, int nnear,
                      sab_terms *t) {
    sab_ray_sums S;
    sab_sweep_rays(c, near, nf, nnear, &S);
    t->gamma += S.gamma;
    t->gv[0] += S.gv0;
    t->gv[1] += S.gv1;
    t->gv[2] += S.gv2;
    t->pm[0] += S.pm0;
    t->pm[1] += S.pm1;
    t->pm[2] += S.pm2;
    t->mg[0] += S.mxx;
    t->mg[1] += S.myy;
    t->mg[2] += S.mzz;
    t->mg[3] += S.mxy;
    t->mg[4] += S.mxz;
    t->mg[5] += S.myz;
    for (int j = 0; j < nnear; j++) /* a face no ray reaches adds zeros */
        sab_sweep_face(c, (size_t)near[j], nf[j].sd, nf[j].gsum, nf[j].gsum[3], t);
}

/* ---------------------------------------------------------------- faces apart */

/* At most this many near faces are tested for the faces-apart path (the test is pairwise). */
#define SAB_APART_MAX 8

/* Where face j lies within the support relative to face k's plane: SAB_FRONT (all on the
 * particle's side, closed), SAB_BEHIND (all on the other side, closed), both (in the plane) or
 * neither (it crosses). Either every vertex of j is on that side, or all of its chord disc. */
enum { SAB_FRONT = 1, SAB_BEHIND = 2 };

/* The height of face j's foot (x0 + sd_j n_j, the centre of its chord disc) over face k's
 * plane, positive on the particle's side; *cs = n_j . n_k. */
static double sab_foot_height(const sab_ctx *c, size_t j, const sab_near_face *nj, size_t k,
                              const sab_near_face *nk, double *cs) {
    double sg = nk->sd < 0 ? 1 : -1; /* sg n_k: towards the particle */
    *cs = sab_dot(c->fn + 3 * j, c->fn + 3 * k);
    return sg * (-nk->sd + nj->sd * *cs);
}

static int sab_face_side(const sab_ctx *c, size_t j, const sab_near_face *nj, size_t k,
                         const sab_near_face *nk) {
    const double *nrm = c->fn + 3 * k, *v = c->fv + 12 * j;
    double sg = nk->sd < 0 ? 1 : -1, tol = 1e-9 * c->k.R; /* sg n: towards the particle */
    double base = sab_dot(nrm, c->fv + 12 * k), lo = INFINITY, hi = -INFINITY;
    int nv = c->dim == 2 ? 2 : c->fnv[j];
    for (int a = 0; a < nv; a++) {
        double h = sg * (sab_dot(nrm, v + 3 * a) - base);
        lo = fmin(lo, h);
        hi = fmax(hi, h);
    }
    /* the disc: its foot's height over k's plane, give or take its radius times the tilt */
    double R = c->k.R, rho = sqrt(fmax(R * R - nj->sd * nj->sd, 0)), cs;
    double hf = sab_foot_height(c, j, nj, k, nk, &cs), tilt = sqrt(fmax(1 - cs * cs, 0));
    return (lo >= -tol || hf - rho * tilt >= -tol ? SAB_FRONT : 0) |
           (hi <= tol || hf + rho * tilt <= tol ? SAB_BEHIND : 0);
}

/* The line where face k's plane cuts face j's, as an edge of j: in j's plane, the unit normal
 * m towards k's particle side and the foot's offset o from the line (o + s >= 0 on that side
 * at a distance s along m). Returns 0 for parallel planes. */
static int sab_plane_cut(const sab_ctx *c, size_t j, const sab_near_face *nj, size_t k,
                         const sab_near_face *nk, double m[3], double *o) {
    const double *fj = c->fn + 3 * j, *fk = c->fn + 3 * k;
    double sg = nk->sd < 0 ? 1 : -1, cs, h = sab_foot_height(c, j, nj, k, nk, &cs);
    for (int i = 0; i < 3; i++) m[i] = sg * (fk[i] - cs * fj[i]);
    double tilt = sqrt(sab_dot(m, m));
    if (!(tilt > 1e-9)) return 0;
    for (int i = 0; i < 3; i++) m[i] /= tilt;
    *o = h / tilt;
    return 1;
}

/* The cut of a face's chord disc, if any (the one line its counted part lies inside of). */
typedef struct {
    int has;
    double m[3], o;
} sab_cut;

/* Adds line (m, o) to face j's cut; a second, different line is more than the tables hold. */
static int sab_cut_add(sab_cut *cut, const double *m, double o, double R) {
    if (!cut->has) {
        cut->has = 1;
        memcpy(cut->m, m, sizeof cut->m);
        cut->o = o;
        return 1;
    }
    return sab_dot(cut->m, m) > 1 - 1e-9 && fabs(cut->o - o) < 1e-7 * R;
}

/* Does face k cover its chord disc on j's particle side? Its disc is inside it, or cut only by
 * its edge on j's plane (an obstacle's wall standing on the bed). */
static int sab_covers_front(const sab_ctx *c, size_t k, const sab_near_face *nk, size_t j,
                            const sab_near_face *nj) {
    if (nk->nact == 0) return 1;
    double m[3], o;
    return nk->nact == 1 && sab_plane_cut(c, k, nk, j, nj, m, &o) &&
           sab_dot(m, nk->m[0]) > 1 - 1e-9 && fabs(o - nk->o[0]) < 1e-7 * c->k.R;
}

/* The faces-apart configuration, where the sweep's sums are the near faces' own integrals
 * added up, each face's counted part being its chord disc cut by at most one line (cut[]):
 * - no face is on the particle's plane, and each face's disc is inside it or cut by one of its
 *   edges (nact <= 1);
 * - each pair of faces j, k lies either each in front of the other's plane (a box's inside at
 *   an edge, a slot: a ray that reaches one inside it never crossed the other's plane and, past
 *   it, cannot come back to the other), or each behind the other's plane (outside a convex
 *   solid's edge: the ray crossed the other's plane before, off its face), or k is in front of
 *   j's plane and covers its own disc there while j reaches behind k's plane (an obstacle's
 *   wall on the bed): then the rays to j behind k's plane cross k first, and j's counted part
 *   is cut by the line where k's plane meets it.
 * Returns 0 where the sweep is needed (a corner: two lines on a face). */
static int sab_faces_apart(const sab_ctx *c, const int32_t *near, const sab_near_face *nf,
                           int nnear, sab_cut *cut) {
    if (nnear > SAB_APART_MAX) return 0;
    double R = c->k.R;
    for (int j = 0; j < nnear; j++) {
        if (nf[j].nact > 1 || fabs(nf[j].sd) < 1e-9 * R) return 0;
        cut[j].has = nf[j].nact == 1;
        if (cut[j].has) {
            memcpy(cut[j].m, nf[j].m[0], sizeof cut[j].m);
            cut[j].o = nf[j].o[0];
        }
    }
    for (int j = 0; j < nnear; j++)
        for (int k = j + 1; k < nnear; k++) {
            if (nf[j].nact < 0 || nf[k].nact < 0) continue; /* no ray reaches it */
            size_t fj = (size_t)near[j], fk = (size_t)near[k];
            int sj = sab_face_side(c, fj, nf + j, fk, nf + k);
            int sk = sab_face_side(c, fk, nf + k, fj, nf + j);
            if ((sj & sk & SAB_FRONT) || (sj & sk & SAB_BEHIND)) continue;
            double m[3], o;
            if ((sk & SAB_FRONT) && sab_covers_front(c, fk, nf + k, fj, nf + j)) {
                if (!sab_plane_cut(c, fj, nf + j, fk, nf + k, m, &o) ||
                    !sab_cut_add(cut + j, m, o, R))
                    return 0;
            } else if ((sj & SAB_FRONT) && sab_covers_front(c, fj, nf + j, fk, nf + k)) {
                if (!sab_plane_cut(c, fk, nf + k, fj, nf + j, m, &o) ||
                    !sab_cut_add(cut + k, m, o, R))
                    return 0;
            } else {
                return 0;
            }
        }
    return 1;
}

/* Adds face f's own integrals over its chord disc (sd: its plane's signed distance), whole
 * (no line in cut, or one beyond the disc: the plane tables) or cut by one line (the edge
 * tables, in the face's frame n, m, l = n x m). A disc wholly outside its line adds nothing. */
static void sab_add_face_tables(const sab_ctx *c, size_t f, double sd, const sab_cut *cut,
                                sab_terms *t) {
    const double *fn = c->fn + 3 * f;
    double d = fabs(sd), sg = sd < 0 ? 1 : -1, R = c->k.R;
    double n[3] = {sg * fn[0], sg * fn[1], sg * fn[2]}, gk[3];
    double rho = sqrt(fmax(R * R - d * d, 0));
    if (!cut->has || cut->o >= rho) {
        double F, lam;
        sab_add_plane_integrals(c, d, n, t, &F, &lam);
        for (int i = 0; i < 3; i++) gk[i] = F * n[i];
        sab_sweep_face(c, f, sd, gk, lam, t);
        return;
    }
    if (cut->o <= -rho) return;
    const double *m = cut->m;
    double l[3] = {0, 0, 0}, v[SAB_EDGE_NT];
    if (c->dim == 3) sab_cross(n, m, l);
    sab_edge_lookup(c, d, cut->o, v);
    t->gamma += v[0];
    for (int i = 0; i < 3; i++) {
        gk[i] = v[1] * n[i] + v[2] * m[i];
        t->gv[i] += gk[i];
        t->pm[i] += v[3] * n[i] + v[4] * m[i];
    }
    sab_sym_add(t->mg, v[5], n);
    sab_sym_add(t->mg, v[6], m);
    sab_sym_add(t->mg, v[7], l);
    sab_sym_add2(t->mg, v[8], n, m);
    sab_sweep_face(c, f, sd, gk, v[9], t);
}

/* The near faces as the sweep sees them; then their own tables where the faces are apart
 * (allow_tables), else the sweep. Returns SAB_PLANE or SAB_SWEEP, -1 on allocation failure. */
static int sab_tables_or_sweep(const sab_ctx *c, const double *x0, const int32_t *near,
                               int nnear, sab_terms *t, int allow_tables) {
    sab_near_face stackbuf[SAB_STACK_NEAR], *nf = stackbuf;
    if (nnear > SAB_STACK_NEAR && !(nf = malloc((size_t)nnear * sizeof *nf))) return -1;
    for (int j = 0; j < nnear; j++) sab_near_face_init(c, (size_t)near[j], x0, nf + j);
    int kind = SAB_SWEEP;
    sab_cut cut[SAB_APART_MAX];
    if (allow_tables && sab_faces_apart(c, near, nf, nnear, cut)) {
        for (int j = 0; j < nnear; j++)
            if (nf[j].nact >= 0) sab_add_face_tables(c, (size_t)near[j], nf[j].sd, cut + j, t);
        kind = SAB_PLANE;
    } else {
        sab_sweep(c, near, nf, nnear, t);
    }
    if (nf != stackbuf) free(nf);
    return kind;
}

/* *t = 0, in 16-byte stores: GCC turns a memset of the 352-byte struct into `rep stosq`,
 * which took 16 ns per call here against 3.6 ns (microbenchmark), for every particle whose
 * cell sees a face, every step (about 1 % of a late 2D dam-break step). */
typedef double sab_v2d __attribute__((vector_size(16), aligned(8), may_alias));
_Static_assert(sizeof(sab_terms) % sizeof(sab_v2d) == 0, "sab_terms: whole 16-byte words");
static inline void sab_terms_clear(sab_terms *t) {
    sab_v2d *p = (sab_v2d *)t;
#pragma GCC unroll 32
    for (size_t k = 0; k < sizeof *t / sizeof(sab_v2d); k++) p[k] = (sab_v2d){0, 0};
}

/* The faces of cand within R of x0 into near (their count returned), the nearest one's distance,
 * index and normal into t (the rest of t cleared), and, when seen is not NULL, the near faces
 * with the side of their plane x0 is on. */
static int sab_collect_near(const sab_ctx *c, const double x0[3], const int32_t *cand,
                            int ncand, int32_t *near, sab_terms *t, sab_seen *seen) {
    int nnear = 0;
    if (seen) seen->n = 0;
    sab_terms_clear(t);
    t->dmin = INFINITY;
    t->fmin = -1;
    for (int j = 0; j < ncand; j++) {
        if (sab_outside_sphere(c, cand[j], x0, c->k.R)) continue; /* wholly beyond R */
        const double *v = c->fv + 12 * cand[j], *nf = c->fn + 3 * cand[j];
        double sd = (x0[0] - v[0]) * nf[0] + (x0[1] - v[1]) * nf[1] + (x0[2] - v[2]) * nf[2];
        if (fabs(sd) >= c->k.R) continue; /* its plane is beyond R */
        if (c->dim == 3) { /* the foot outside an edge by o: the face is at least
                            * sqrt(sd^2 + o^2) away */
            const double *fe = c->fe + 16 * cand[j];
            double o = 0;
            for (int k = 0; k < 4; k++) {
                double ok = sab_dot(fe + 4 * k, x0) - fe[4 * k + 3];
                o = ok < o ? ok : o;
            }
            if (sd * sd + o * o >= c->k.R * c->k.R) continue;
        }
        double n[3], d = sab_face_distance(c, cand[j], x0, n);
        if (d >= c->k.R) continue;
        near[nnear++] = cand[j];
        if (seen) {
            seen->face[seen->n] = cand[j];
            seen->side[seen->n++] = (int8_t)(sd > 0 ? 1 : sd < 0 ? -1 : 0);
        }
        if (d < t->dmin) {
            t->dmin = d;
            t->fmin = cand[j];
            memcpy(t->nmin, n, sizeof n);
        }
    }
    return nnear;
}

static int sab_classify(const sab_ctx *c, const double x0[3], const int32_t *cand, int ncand,
                        int32_t *near, sab_terms *t, int allow_plane, sab_seen *seen);

/* The near faces go into a stack buffer, or a heap one when there are many (fine terrain). */
static int sab_compute_mode(const sab_ctx *c, const double x0[3], const int32_t *cand, int ncand,
                            sab_terms *t, int allow_plane, sab_seen *seen) {
    int32_t stackbuf[SAB_STACK_FACES], *near = stackbuf;
    if (ncand > SAB_STACK_FACES && !(near = malloc((size_t)ncand * sizeof(int32_t)))) {
        sab_terms_clear(t);
        return -1;
    }
    int kind = sab_classify(c, x0, cand, ncand, near, t, allow_plane, seen);
    if (near != stackbuf) free(near);
    return kind;
}

int sab_compute_rays(const sab_ctx *c, const double x0[3], const int32_t *cand, int ncand,
                     sab_terms *t) {
    return sab_compute_mode(c, x0, cand, ncand, t, 0, NULL);
}

int sab_compute(const sab_ctx *c, const double x0[3], const int32_t *cand, int ncand,
                sab_terms *t) {
    return sab_compute_mode(c, x0, cand, ncand, t, 1, NULL);
}

int sab_compute_seen(const sab_ctx *c, const double x0[3], const int32_t *cand, int ncand,
                     sab_terms *t, sab_seen *seen) {
    return sab_compute_mode(c, x0, cand, ncand, t, 1, seen);
}

int sab_near_seen(const sab_ctx *c, const double x0[3], const int32_t *cand, int ncand,
                  sab_seen *seen) {
    int32_t stackbuf[SAB_STACK_FACES], *near = stackbuf;
    if (ncand > SAB_STACK_FACES && !(near = malloc((size_t)ncand * sizeof(int32_t)))) return -1;
    sab_terms t;
    sab_collect_near(c, x0, cand, ncand, near, &t, seen);
    if (near != stackbuf) free(near);
    return 0;
}

/* Tolerance of the tiled-surface fast path: inside the support's chord disc (radius rho), every
 * near face's plane departs from the nearest face's plane by at most |d_j - d_0| + rho sin(angle)
 * <= SAB_TILE_DEV R (a bound: the departure is smaller on one side of the tilt). A triangulated
 * DEM bends by a degree or two from cell to cell, and 0.05 lets most terrain particles take the
 * plane tables; the result differs from the sweep over the true faces by the faces' curvature
 * inside the support. Measured on the demo valley (4 m cells, h = 2.6 m): gamma within 0.001,
 * the wall gradient within 4.4 % (mostly its direction: the nearest face's normal instead of the
 * mean normal); tests/unit/test_sabound.c bounds both on a curved terrain. */
#define SAB_TILE_DEV 0.05
#define SAB_TILE_RING 16 /* the size of sab_ctx.ring / 2 */

/* Is the support's chord disc on the plane (x0, n) at distance d covered by the near faces?
 * Sampled at the foot point and SAB_TILE_RING points each on the disc's rim and half-radius
 * circle; each sample, projected on a face's plane, must lie inside some near face. */
#define SAB_TILE_SAMPLES (2 * SAB_TILE_RING + 1)
SPATE_HOT static int sab_disc_covered(const sab_ctx *c, const double *x0, const double *n,
                                      double d, const int32_t *near, int nnear) {
    double R = c->k.R, rho = sqrt(fmax(R * R - d * d, 0));
    double u[3] = {0, 0, 0}, w[3];
    int ax = fabs(n[0]) < 0.9 ? 0 : 1;
    u[ax] = 1;
    double un = sab_dot(u, n);
    for (int i = 0; i < 3; i++) u[i] -= un * n[i];
    double ul = sqrt(sab_dot(u, u));
    for (int i = 0; i < 3; i++) u[i] /= ul;
    sab_cross(n, u, w);
    double px[SAB_TILE_SAMPLES], py[SAB_TILE_SAMPLES], pz[SAB_TILE_SAMPLES];
    double cov[SAB_TILE_SAMPLES]; /* > 0: inside some near face */
    for (int k = 0; k < SAB_TILE_SAMPLES; k++) {
        double rr = k == 0 ? 0 : k <= SAB_TILE_RING ? rho * 0.999 : 0.5 * rho;
        const double *cs = c->ring + 2 * (k % SAB_TILE_RING);
        double p[3];
        for (int i = 0; i < 3; i++) p[i] = x0[i] - d * n[i] + rr * (cs[0] * u[i] + cs[1] * w[i]);
        px[k] = p[0];
        py[k] = p[1];
        pz[k] = p[2];
        cov[k] = 0;
    }
    /* every sample against every near face, a vector loop over the samples per face (the
     * test of sab_in_face: inside all four edge half-planes, which are normal to the face, so
     * testing a sample is testing its projection on the face's plane) */
    for (int j = 0; j < nnear; j++) {
        const double *fe = c->fe + 16 * near[j];
        const double a0 = fe[0], a1 = fe[1], a2 = fe[2], oa = fe[3], b0 = fe[4], b1 = fe[5],
                     b2 = fe[6], ob = fe[7], c0 = fe[8], c1 = fe[9], c2 = fe[10], oc = fe[11],
                     d0 = fe[12], d1 = fe[13], d2 = fe[14], od = fe[15];
#pragma omp simd
        for (int k = 0; k < SAB_TILE_SAMPLES; k++) {
            double x = px[k], y = py[k], z = pz[k];
            /* as 0/1 factors: GCC 12 vectorises these, not the same with & of int masks */
            double ia = a0 * x + a1 * y + a2 * z >= oa, ib = b0 * x + b1 * y + b2 * z >= ob;
            double ic = c0 * x + c1 * y + c2 * z >= oc, id = d0 * x + d1 * y + d2 * z >= od;
            cov[k] += ia * ib * ic * id;
        }
    }
    for (int k = 0; k < SAB_TILE_SAMPLES; k++)
        if (!(cov[k] > 0)) return 0;
    return 1;
}

/* Tiled surface (a terrain of many nearly coplanar faces, or a bed split into tiles): every
 * near face lies on nearly the nearest face's plane and together they cover the support's chord
 * disc. Then the plane tables apply, with the nearest face's plane, velocity and slip. */
static int sab_tiled_plane(const sab_ctx *c, const double *x0, const int32_t *near, int nnear,
                           const sab_terms *t) {
    if (c->dim != 3 || t->fmin < 0) return 0;
    const double *n0 = t->nmin;
    const double *v0 = c->fv + 12 * t->fmin;
    double d0 = sab_dot(n0, x0) - sab_dot(n0, v0);
    if (!(d0 > 0) || fabs(d0 - t->dmin) > 1e-9 * c->k.R) return 0; /* foot outside the face */
    double R = c->k.R, rho = sqrt(fmax(R * R - d0 * d0, 0));
    for (int j = 0; j < nnear; j++) {
        const double *nf = c->fn + 3 * near[j], *v = c->fv + 12 * near[j];
        double cs = sab_dot(nf, n0), sg = cs < 0 ? -1 : 1;
        double sn = sqrt(fmax(1 - cs * cs, 0));
        double dj = sg * (sab_dot(nf, x0) - sab_dot(nf, v));
        if (sg * cs < 0.9 || fabs(dj - d0) + rho * sn > SAB_TILE_DEV * R) return 0;
    }
    return sab_disc_covered(c, x0, n0, d0, near, nnear);
}

static int sab_classify(const sab_ctx *c, const double x0[3], const int32_t *cand, int ncand,
                        int32_t *near, sab_terms *t, int allow_plane, sab_seen *seen) {
    int nnear = sab_collect_near(c, x0, cand, ncand, near, t, seen);
    if (!nnear) return SAB_NONE;
    if (allow_plane && nnear > 1 && sab_tiled_plane(c, x0, near, nnear, t)) {
        size_t f = (size_t)t->fmin;
        sab_terms_from_plane(c, t->dmin, t->nmin, c->fvel + 3 * f, c->fslip[f], t);
        return SAB_PLANE;
    }
    if (allow_plane && nnear == 1) {
        /* fast path: the face's chord of the support lies inside the face */
        double d = t->dmin, R = c->k.R, chord = sqrt(R * R - d * d);
        size_t f = t->fmin;
        const double *nf = c->fn + 3 * f, *v = c->fv + 12 * f;
        double sd = fabs((x0[0] - v[0]) * nf[0] + (x0[1] - v[1]) * nf[1] + (x0[2] - v[2]) * nf[2]);
        if (fabs(sd - d) < 1e-12 * R && sab_foot_margin(c, f, x0) >= chord) {
            sab_terms_from_plane(c, d, t->nmin, c->fvel + 3 * f, c->fslip[f], t);
            return SAB_PLANE;
        }
    }
    return sab_tables_or_sweep(c, x0, near, nnear, t, allow_plane);
}
