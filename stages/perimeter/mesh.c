/* spate-perimeter: structures from meshes read with Assimp, placed and repaired (perimeter.h). */
#include "perimeter.h"

#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "../../common/log.h"

#define MESH_DEGENERATE_REL 1e-12 /* |cross| below this times the longest edge squared: no area */
#define MESH_PLACED_MAX 1e8       /* m from the study origin: past it no terrain can be */
#define MESH_ULP_WARN 1e-3        /* m: coarser single-precision steps in the file are a warning */

typedef struct {
    double *v;        /* nv x 3, local coordinates */
    int32_t *f;       /* nf x 3 vertex indices */
    size_t nv, vcap, nf, fcap;
    double raw_max;   /* largest |coordinate| in the file, before any transform */
    /* the first fault mesh_collect found (MESH_BAD_*): the mesh, its face or vertex, the index */
    int bad;
    unsigned bad_mesh, bad_item, bad_index, bad_count;
} mesh_soup;

/* what mesh_collect refuses: a face naming a vertex the mesh does not have, a vertex that is
 * not a finite number, a vertex placed (scale, rotation, position) beyond MESH_PLACED_MAX */
enum { MESH_BAD_INDEX = 1, MESH_BAD_VERTEX = 2, MESH_BAD_PLACED = 3 };

/* Placement of mesh coordinates: local = R (scale p) + shift, R about +z. */
typedef struct {
    double scale, cs, sn, shift[3];
} mesh_place;

static void mesh_soup_free(mesh_soup *m) {
    free(m->v);
    free(m->f);
    memset(m, 0, sizeof *m);
}

static int mesh_reserve(void **p, size_t *cap, size_t need, size_t rowbytes) {
    if (need <= *cap) return 0;
    size_t nc = *cap ? 2 * *cap : 256;
    while (nc < need) nc *= 2;
    void *q = realloc(*p, nc * rowbytes);
    if (!q) return -1;
    *p = q;
    *cap = nc;
    return 0;
}

/* 4 x 4 row-major matrices in double: c = a b. */
static void mesh_matmul(const double a[16], const double b[16], double c[16]) {
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++) s += a[4 * i + k] * b[4 * k + j];
            c[4 * i + j] = s;
        }
}

/* Appends the triangles of every mesh of node n and its children, vertices transformed by the
 * accumulated node transforms (in double) and then placed. Point and line primitives are
 * counted in rep->ignored. -1 out of memory; -2 a face index out of range or a vertex that is
 * not finite (m->bad and what follows it say which). */
/* Records fault `what` in item `item` (a face or vertex) of mesh `mesh`; returns -2. */
static int mesh_fault(mesh_soup *m, int what, unsigned mesh, unsigned item, unsigned index,
                      unsigned count) {
    m->bad = what;
    m->bad_mesh = mesh;
    m->bad_item = item;
    m->bad_index = index;
    m->bad_count = count;
    return -2;
}

static int mesh_collect(const struct aiScene *sc, const struct aiNode *n, const double parent[16],
                        const mesh_place *pl, mesh_soup *m, perim_mesh_report *rep) {
    const struct aiMatrix4x4 *t = &n->mTransformation;
    double loc[16] = {t->a1, t->a2, t->a3, t->a4, t->b1, t->b2, t->b3, t->b4,
                      t->c1, t->c2, t->c3, t->c4, t->d1, t->d2, t->d3, t->d4};
    double g[16];
    mesh_matmul(parent, loc, g);
    for (unsigned i = 0; i < n->mNumMeshes; i++) {
        if (n->mMeshes[i] >= sc->mNumMeshes) continue;
        const struct aiMesh *me = sc->mMeshes[n->mMeshes[i]];
        size_t base = m->nv;
        if (m->nv + me->mNumVertices > INT32_MAX ||
            mesh_reserve((void **)&m->v, &m->vcap, m->nv + me->mNumVertices, 3 * sizeof *m->v) <
                0 ||
            mesh_reserve((void **)&m->f, &m->fcap, m->nf + me->mNumFaces, 3 * sizeof *m->f) < 0)
            return -1;
        for (unsigned j = 0; j < me->mNumVertices; j++) {
            double p[3] = {me->mVertices[j].x, me->mVertices[j].y, me->mVertices[j].z}, q[3];
            if (!(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2])))
                return mesh_fault(m, MESH_BAD_VERTEX, n->mMeshes[i], j, 0, me->mNumVertices);
            for (int r = 0; r < 3; r++) m->raw_max = fmax(m->raw_max, fabs(p[r]));
            for (int r = 0; r < 3; r++)
                q[r] = (g[4 * r] * p[0] + g[4 * r + 1] * p[1] + g[4 * r + 2] * p[2] + g[4 * r + 3]) *
                       pl->scale;
            double *v = m->v + 3 * m->nv++;
            v[0] = pl->cs * q[0] - pl->sn * q[1] + pl->shift[0];
            v[1] = pl->sn * q[0] + pl->cs * q[1] + pl->shift[1];
            v[2] = q[2] + pl->shift[2];
            if (!(fabs(v[0]) <= MESH_PLACED_MAX && fabs(v[1]) <= MESH_PLACED_MAX &&
                  fabs(v[2]) <= MESH_PLACED_MAX))
                return mesh_fault(m, MESH_BAD_PLACED, n->mMeshes[i], j, 0, me->mNumVertices);
        }
        for (unsigned j = 0; j < me->mNumFaces; j++) {
            const struct aiFace *fa = &me->mFaces[j];
            if (fa->mNumIndices != 3) {
                rep->ignored++;
                continue;
            }
            for (int k = 0; k < 3; k++)
                if (fa->mIndices[k] >= me->mNumVertices)
                    return mesh_fault(m, MESH_BAD_INDEX, n->mMeshes[i], j, fa->mIndices[k],
                                      me->mNumVertices);
            int32_t *f = m->f + 3 * m->nf++;
            for (int k = 0; k < 3; k++) f[k] = (int32_t)(base + fa->mIndices[k]);
            rep->faces_read++;
        }
    }
    for (unsigned i = 0; i < n->mNumChildren; i++) {
        int rc = mesh_collect(sc, n->mChildren[i], g, pl, m, rep);
        if (rc < 0) return rc;
    }
    return 0;
}

/* ---- exact vertex welding ---- */

static const double *mesh_sort_v;
static int mesh_vcmp(const void *a, const void *b) {
    const double *p = mesh_sort_v + 3 * *(const int32_t *)a, *q = mesh_sort_v + 3 * *(const int32_t *)b;
    for (int i = 0; i < 3; i++)
        if (p[i] != q[i]) return p[i] < q[i] ? -1 : 1;
    return (*(const int32_t *)a > *(const int32_t *)b) - (*(const int32_t *)a < *(const int32_t *)b);
}

/* Vertices with identical coordinates (also across the meshes of one file) become one, so
 * that faces meeting there share edges. */
static int mesh_weld(mesh_soup *m) {
    int32_t *ord = malloc((m->nv ? m->nv : 1) * sizeof *ord);
    int32_t *map = malloc((m->nv ? m->nv : 1) * sizeof *map);
    if (!ord || !map) {
        free(ord);
        free(map);
        return -1;
    }
    for (size_t i = 0; i < m->nv; i++) ord[i] = (int32_t)i;
    mesh_sort_v = m->v;
    qsort(ord, m->nv, sizeof *ord, mesh_vcmp);
    for (size_t i = 0; i < m->nv; i++) {
        const double *p = m->v + 3 * ord[i];
        if (i > 0 && memcmp(p, m->v + 3 * ord[i - 1], 3 * sizeof *p) == 0)
            map[ord[i]] = map[ord[i - 1]];
        else
            map[ord[i]] = ord[i];
    }
    for (size_t i = 0; i < 3 * m->nf; i++) m->f[i] = map[m->f[i]];
    free(ord);
    free(map);
    return 0;
}

/* ---- degenerate and duplicate faces ---- */

static int mesh_degenerate(const mesh_soup *m, const int32_t *f) {
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) return 1;
    const double *a = m->v + 3 * f[0], *b = m->v + 3 * f[1], *c = m->v + 3 * f[2];
    double e1[3], e2[3], e3[3], x[3];
    for (int i = 0; i < 3; i++) e1[i] = b[i] - a[i], e2[i] = c[i] - a[i], e3[i] = c[i] - b[i];
    x[0] = e1[1] * e2[2] - e1[2] * e2[1];
    x[1] = e1[2] * e2[0] - e1[0] * e2[2];
    x[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double l = fmax(fmax(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2],
                         e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]),
                    e3[0] * e3[0] + e3[1] * e3[1] + e3[2] * e3[2]);
    return sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) <= MESH_DEGENERATE_REL * l;
}

typedef struct {
    int32_t k[3]; /* sorted vertex indices */
    int32_t f;    /* face */
} mesh_key;

static int mesh_kcmp(const void *a, const void *b) {
    const mesh_key *p = a, *q = b;
    for (int i = 0; i < 3; i++)
        if (p->k[i] != q->k[i]) return p->k[i] < q->k[i] ? -1 : 1;
    return (p->f > q->f) - (p->f < q->f);
}

/* Removes degenerate faces, then every face with the vertex set of an earlier one. */
static int mesh_clean(mesh_soup *m, perim_mesh_report *rep) {
    size_t n = 0;
    for (size_t f = 0; f < m->nf; f++) {
        if (mesh_degenerate(m, m->f + 3 * f)) {
            rep->degenerate++;
            continue;
        }
        memmove(m->f + 3 * n++, m->f + 3 * f, 3 * sizeof *m->f);
    }
    m->nf = n;
    mesh_key *key = malloc((n ? n : 1) * sizeof *key);
    uint8_t *drop = calloc(n ? n : 1, 1);
    if (!key || !drop) {
        free(key);
        free(drop);
        return -1;
    }
    for (size_t f = 0; f < n; f++) {
        int32_t *k = key[f].k, *v = m->f + 3 * f;
        int32_t lo = v[0] < v[1] ? v[0] : v[1], hi = v[0] < v[1] ? v[1] : v[0];
        k[0] = v[2] < lo ? v[2] : lo;
        k[2] = v[2] > hi ? v[2] : hi;
        k[1] = v[0] + v[1] + v[2] - k[0] - k[2];
        key[f].f = (int32_t)f;
    }
    qsort(key, n, sizeof *key, mesh_kcmp);
    for (size_t i = 1; i < n; i++)
        if (memcmp(key[i].k, key[i - 1].k, sizeof key[i].k) == 0) drop[key[i].f] = 1;
    size_t j = 0;
    for (size_t f = 0; f < n; f++) {
        if (drop[f]) {
            rep->duplicates++;
            continue;
        }
        memmove(m->f + 3 * j++, m->f + 3 * f, 3 * sizeof *m->f);
    }
    m->nf = j;
    free(key);
    free(drop);
    return 0;
}

/* ---- orientation ---- */

typedef struct {
    int32_t lo, hi; /* vertex indices, lo < hi */
    int32_t f;      /* face */
    int8_t fwd;     /* the face runs lo -> hi */
    int8_t side;    /* edge i of the face: from f[i] to f[(i + 1) % 3] */
} mesh_edge;

static int mesh_ecmp(const void *a, const void *b) {
    const mesh_edge *p = a, *q = b;
    if (p->lo != q->lo) return p->lo < q->lo ? -1 : 1;
    if (p->hi != q->hi) return p->hi < q->hi ? -1 : 1;
    return (p->f > q->f) - (p->f < q->f);
}

/* Neighbour of face f across its edge i (nb[3 f + i], -1 for none) and whether both faces run
 * along that edge in the same direction (same[3 f + i]: then one of them must be reversed).
 * Only edges with exactly two faces join faces; open and non-manifold edges are counted. */
static int mesh_adjacency(const mesh_soup *m, int32_t *nb, uint8_t *same, perim_mesh_report *rep) {
    size_t ne = 3 * m->nf;
    mesh_edge *e = malloc((ne ? ne : 1) * sizeof *e);
    if (!e) return -1;
    for (size_t f = 0; f < m->nf; f++)
        for (int i = 0; i < 3; i++) {
            int32_t u = m->f[3 * f + i], v = m->f[3 * f + (i + 1) % 3];
            e[3 * f + i] = (mesh_edge){u < v ? u : v, u < v ? v : u, (int32_t)f, u < v, (int8_t)i};
        }
    qsort(e, ne, sizeof *e, mesh_ecmp);
    for (size_t i = 0; i < ne; i++) nb[i] = -1;
    for (size_t i = 0; i < ne;) {
        size_t j = i + 1;
        while (j < ne && e[j].lo == e[i].lo && e[j].hi == e[i].hi) j++;
        if (j - i == 1) {
            rep->open_edges++;
        } else if (j - i == 2) {
            const mesh_edge *a = &e[i], *b = &e[i + 1];
            nb[3 * a->f + a->side] = b->f;
            nb[3 * b->f + b->side] = a->f;
            same[3 * a->f + a->side] = same[3 * b->f + b->side] = a->fwd == b->fwd;
        } else {
            rep->nonmanifold_edges++;
        }
        i = j;
    }
    free(e);
    return 0;
}

/* Signed volume of each shell (faces f with shell[f] = 0..ns-1, reversed where flip[f]),
 * relative to the shell's vertex centroid: sum of det(a - o, b - o, c - o) / 6 (divergence
 * theorem); positive for a closed shell whose normals point outward. vol has ns entries. */
static int mesh_shell_volumes(const mesh_soup *m, const int32_t *shell, const uint8_t *flip,
                              size_t ns, double *vol) {
    double *o = calloc(4 * ns, sizeof *o); /* centroid sums and counts */
    if (!o) return -1;
    for (size_t f = 0; f < m->nf; f++) {
        double *os = o + 4 * shell[f];
        for (int i = 0; i < 3; i++, os[3]++)
            for (int d = 0; d < 3; d++) os[d] += m->v[3 * m->f[3 * f + i] + d];
    }
    for (size_t k = 0; k < ns; k++) {
        vol[k] = 0.0;
        for (int d = 0; d < 3; d++) o[4 * k + d] /= o[4 * k + 3];
    }
    for (size_t f = 0; f < m->nf; f++) {
        const double *os = o + 4 * shell[f];
        double p[3][3];
        for (int i = 0; i < 3; i++)
            for (int d = 0; d < 3; d++) p[i][d] = m->v[3 * m->f[3 * f + i] + d] - os[d];
        double det = p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) -
                     p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
                     p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0]);
        vol[shell[f]] += (flip[f] ? -det : det) / 6.0;
    }
    free(o);
    return 0;
}

/* Labels the shell of every face by breadth-first search over shared edges; each face reached
 * takes the orientation (flip) that runs the shared edge opposite to its neighbour. Edges whose
 * faces cannot agree (a non-orientable shell) are counted in rep->conflicts. Returns the number
 * of shells. */
static size_t mesh_bfs(size_t nf, const int32_t *nb, const uint8_t *same, int32_t *shell,
                       uint8_t *flip, int32_t *queue, perim_mesh_report *rep) {
    for (size_t f = 0; f < nf; f++) shell[f] = -1;
    int32_t ns = 0;
    for (size_t s = 0; s < nf; s++) {
        if (shell[s] >= 0) continue;
        size_t head = 0, tail = 0;
        shell[s] = ns;
        queue[tail++] = (int32_t)s;
        while (head < tail) {
            int32_t f = queue[head++];
            for (int i = 0; i < 3; i++) {
                int32_t g = nb[3 * f + i];
                if (g < 0) continue;
                uint8_t want = flip[f] ^ same[3 * f + i];
                if (shell[g] < 0) {
                    shell[g] = ns;
                    flip[g] = want;
                    queue[tail++] = g;
                } else if (flip[g] != want && g > f) {
                    rep->conflicts++; /* seen from both faces: counted from the lower one */
                }
            }
        }
        ns++;
    }
    return (size_t)ns;
}

/* Consistent orientation (mesh_bfs), then each shell reversed as a whole if its signed volume
 * is negative, so that closed shells face outward. The faces are rewritten in place. */
static int mesh_orient(mesh_soup *m, perim_mesh_report *rep) {
    size_t nf = m->nf;
    int32_t *nb = malloc(3 * nf * sizeof *nb), *shell = malloc(nf * sizeof *shell);
    int32_t *queue = malloc(nf * sizeof *queue);
    uint8_t *same = calloc(3 * nf, 1), *flip = calloc(nf, 1);
    double *vol = NULL;
    int rc = -1;
    if (!nb || !shell || !queue || !same || !flip || mesh_adjacency(m, nb, same, rep) < 0)
        goto out;
    rep->shells = mesh_bfs(nf, nb, same, shell, flip, queue, rep);
    vol = malloc(rep->shells * sizeof *vol);
    if (!vol || mesh_shell_volumes(m, shell, flip, rep->shells, vol) < 0) goto out;
    rep->volume = 0.0;
    for (size_t k = 0; k < rep->shells; k++) rep->volume += fabs(vol[k]);
    for (size_t f = 0; f < nf; f++) {
        if (vol[shell[f]] < 0) flip[f] ^= 1;
        if (!flip[f]) continue;
        int32_t t = m->f[3 * f + 1];
        m->f[3 * f + 1] = m->f[3 * f + 2];
        m->f[3 * f + 2] = t;
        rep->flipped++;
    }
    rc = 0;
out:
    free(nb);
    free(shell);
    free(queue);
    free(same);
    free(flip);
    free(vol);
    return rc;
}

/* ---- placement check and storage ---- */

/* Error when the structure's plan bounding box misses the terrain's extent, warning when it
 * reaches outside. */
static int mesh_check_extent(const case_t *c, const case_structure *s, const ter_grid *t,
                             const mesh_soup *m) {
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t f = 0; f < 3 * m->nf; f++)
        for (int d = 0; d < 2; d++) {
            double x = m->v[3 * m->f[f] + d];
            lo[d] = fmin(lo[d], x);
            hi[d] = fmax(hi[d], x);
        }
    double elo[2] = {t->gt[0] - t->origin[0], t->gt[3] + (double)t->ny * t->gt[5] - t->origin[1]};
    double ehi[2] = {t->gt[0] + (double)t->nx * t->gt[1] - t->origin[0], t->gt[3] - t->origin[1]};
    int miss = 0, out = 0;
    for (int d = 0; d < 2; d++) {
        miss |= hi[d] < elo[d] || lo[d] > ehi[d];
        out |= lo[d] < elo[d] - 1e-9 || hi[d] > ehi[d] + 1e-9;
    }
    if (!miss && !out) return 0;
    const double *o = t->origin;
    char what[512];
    snprintf(what, sizeof what,
             "plan extent x %.3f..%.3f, y %.3f..%.3f (map) %s the terrain's x %.3f..%.3f, "
             "y %.3f..%.3f",
             lo[0] + o[0], hi[0] + o[0], lo[1] + o[1], hi[1] + o[1],
             miss ? "lies outside" : "reaches outside", elo[0] + o[0], ehi[0] + o[0],
             elo[1] + o[1], ehi[1] + o[1]);
    if (miss) {
        log_error("%s:%d: [structure:%s]: %s: %s (check position)", c->path, s->line, s->name,
                  s->mesh, what);
        return -1;
    }
    log_warn("%s:%d: [structure:%s]: %s: %s", c->path, s->line, s->name, s->mesh, what);
    return 0;
}

/* Adds the used vertices and the triangles of m to b. */
static int mesh_store(const mesh_soup *m, const case_structure *s, int group, boundary_set *b) {
    int32_t *map = malloc((m->nv ? m->nv : 1) * sizeof *map);
    if (!map) return -1;
    for (size_t i = 0; i < m->nv; i++) map[i] = -1;
    int rc = 0;
    for (size_t f = 0; f < m->nf && rc == 0; f++) {
        int32_t idx[3];
        for (int i = 0; i < 3 && rc == 0; i++) {
            int32_t v = m->f[3 * f + i];
            if (map[v] < 0) map[v] = boundary_add_vertex(b, m->v[3 * v], m->v[3 * v + 1], m->v[3 * v + 2]);
            if ((idx[i] = map[v]) < 0) rc = -1;
        }
        if (rc == 0 && boundary_add_face(b, idx, 3, s->slip, NULL, group) < 0) rc = -1;
    }
    free(map);
    return rc;
}

#define MESH_PLY_HEADER_MAX 65536 /* bytes: a PLY header longer than this is refused */

/* Refuses a PLY file whose header has no end_header line within MESH_PLY_HEADER_MAX bytes:
 * Assimp's PLY reader loops forever on such a header. Other files pass (their own readers
 * judge them). 0, or -1 after log_error. */
static int mesh_check_ply_header(const case_t *c, const case_structure *s) {
    FILE *f = fopen(s->mesh, "rb");
    if (!f) return 0; /* Assimp names the file it cannot open */
    char *buf = malloc(MESH_PLY_HEADER_MAX + 1);
    size_t n = buf ? fread(buf, 1, MESH_PLY_HEADER_MAX, f) : 0;
    fclose(f);
    if (!buf) return 0;
    buf[n] = 0;
    int rc = 0;
    if (n >= 4 && !memcmp(buf, "ply", 3) && (buf[3] == '\n' || buf[3] == '\r')) {
        const char *e = buf;
        while ((e = strstr(e, "end_header")) && !(e > buf && (e[-1] == '\n' || e[-1] == '\r')))
            e++;
        if (!e) {
            log_error("%s:%d: [structure:%s]: %s: a PLY file whose header has no end_header line "
                      "in its first %d bytes (a truncated or damaged file)",
                      c->path, s->line, s->name, s->mesh, MESH_PLY_HEADER_MAX);
            rc = -1;
        }
    }
    free(buf);
    return rc;
}

/* Reads the file into m, placed; -1 after log_error. */
static int mesh_read(const case_t *c, const case_structure *s, const ter_grid *t, mesh_soup *m,
                     perim_mesh_report *rep) {
    if (mesh_check_ply_header(c, s)) return -1;
    const struct aiScene *sc =
        aiImportFile(s->mesh, aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                   aiProcess_JoinIdenticalVertices);
    if (!sc) {
        log_error("%s:%d: [structure:%s]: %s: cannot read the mesh: %s", c->path, s->line, s->name,
                  s->mesh, aiGetErrorString());
        return -1;
    }
    const double pi = 3.14159265358979323846, a = s->rotation * pi / 180.0;
    mesh_place pl = {s->scale, cos(a), sin(a),
                     {s->position[0] - t->origin[0], s->position[1] - t->origin[1],
                      s->position[2] - t->origin[2]}};
    static const double eye[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    int rc = sc->mRootNode ? mesh_collect(sc, sc->mRootNode, eye, &pl, m, rep) : 0;
    aiReleaseImport(sc);
    if (rc == -1) log_error("%s: out of memory reading the mesh", s->mesh);
    if (rc == -2 && m->bad == MESH_BAD_INDEX)
        log_error("%s:%d: [structure:%s]: %s: mesh %u, face %u uses vertex %u, but the mesh has "
                  "%u vertices (0 to %u)",
                  c->path, s->line, s->name, s->mesh, m->bad_mesh, m->bad_item, m->bad_index,
                  m->bad_count, m->bad_count ? m->bad_count - 1 : 0);
    if (rc == -2 && m->bad == MESH_BAD_VERTEX)
        log_error("%s:%d: [structure:%s]: %s: mesh %u, vertex %u is not a finite number",
                  c->path, s->line, s->name, s->mesh, m->bad_mesh, m->bad_item);
    if (rc == -2 && m->bad == MESH_BAD_PLACED)
        log_error("%s:%d: [structure:%s]: %s: mesh %u, vertex %u lands more than %g m from the "
                  "study's origin once placed (scale %g, position %g %g %g): no terrain is there",
                  c->path, s->line, s->name, s->mesh, m->bad_mesh, m->bad_item, MESH_PLACED_MAX,
                  s->scale, s->position[0], s->position[1], s->position[2]);
    if (rc < 0) return -1;
    /* Assimp stores coordinates in single precision (ai_real = float): relative spacing 2^-23 */
    double ulp = m->raw_max * 0x1p-23;
    if (rc == 0 && ulp > MESH_ULP_WARN)
        log_warn("%s:%d: [structure:%s]: %s: coordinates up to %.0f m are read in single "
                 "precision (steps of %.3g m); store the mesh around a local point and give its "
                 "map coordinates as position", c->path, s->line, s->name, s->mesh, m->raw_max, ulp);
    return rc;
}

int perim_structure(const case_t *c, int index, const ter_grid *t, boundary_set *b,
                    perim_mesh_report *rep) {
    const case_structure *s = &c->structures[index];
    memset(rep, 0, sizeof *rep);
    snprintf(rep->name, sizeof rep->name, "%s", s->name);
    snprintf(rep->mesh, sizeof rep->mesh, "%s", s->mesh);
    if (!(s->scale > 0) || !isfinite(s->scale)) {
        log_error("%s:%d: [structure:%s]: scale: must be > 0, got %g", c->path, s->line, s->name,
                  s->scale);
        return -1;
    }
    mesh_soup m = {0};
    int rc = -1;
    if (mesh_read(c, s, t, &m, rep) < 0) goto out;
    if (mesh_weld(&m) < 0 || mesh_clean(&m, rep) < 0) {
        log_error("%s: out of memory repairing the mesh", s->mesh);
        goto out;
    }
    if (m.nf == 0) {
        log_error("%s:%d: [structure:%s]: %s: no triangle %s (%zu read, %zu degenerate, "
                  "%zu duplicates)", c->path, s->line, s->name, s->mesh,
                  rep->faces_read ? "left after repair" : "in the mesh", rep->faces_read,
                  rep->degenerate, rep->duplicates);
        goto out;
    }
    if (mesh_orient(&m, rep) < 0) {
        log_error("%s: out of memory orienting the mesh", s->mesh);
        goto out;
    }
    if (mesh_check_extent(c, s, t, &m) < 0) goto out;
    if (rep->open_edges)
        log_warn("%s:%d: [structure:%s]: %s: the mesh is open: %zu edges with a single face",
                 c->path, s->line, s->name, s->mesh, rep->open_edges);
    if (rep->nonmanifold_edges)
        log_warn("%s:%d: [structure:%s]: %s: %zu non-manifold edges (more than two faces)",
                 c->path, s->line, s->name, s->mesh, rep->nonmanifold_edges);
    if (rep->conflicts)
        log_warn("%s:%d: [structure:%s]: %s: not orientable: %zu edges keep neighbours "
                 "running the same way", c->path, s->line, s->name, s->mesh, rep->conflicts);
    if (mesh_store(&m, s, PERIM_GROUP_STRUCTURE0 + index, b) < 0) goto out;
    rep->faces = m.nf;
    rc = 0;
out:
    mesh_soup_free(&m);
    return rc;
}
