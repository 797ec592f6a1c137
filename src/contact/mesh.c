/* stance — contact meshes (include/stance/contact/mesh.h; file format in params/README.md,
 * "Contact"): the mesh file reader, the checks and derived fields (face areas and
 * centroids, the bounding-volume tree in which src/contact/contact.c culls the faces
 * above the floor) and the mirror image of a mesh. */
#include "stance/base/error.h"
#include "stance/contact/mesh.h"
#include "stance/math/spatial.h"
#include "stance/io/textline.h"
#include "contact/mesh_file.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CT_MAXTOK  8

/* ------------------------------------------------------------------ line reader */

int stance_mesh_open_text(stance_textline_reader *r, const char *path, char *err, size_t errlen)
{
    if (strlen(path) >= CT_PATHBUF) {
        stance_err_set(err, errlen, "%.64s...: path too long", path);
        return -1;
    }
    return stance_textline_open(r, path, CT_MAXTOK, STANCE_TL_FINITE_WORD | STANCE_TL_NONFINITE_NOTE,
                          err, errlen);
}

/* a vertex index: decimal digits only, < limit */
static int tok_index(stance_textline_reader *r, int i, int limit, int *v)
{
    const char *s = r->tok[i];
    size_t n = strlen(s), k;
    long x = 0;
    if (n == 0 || n > 9 || strspn(s, "0123456789") != n)
        return stance_textline_fail(r, "%s: expected a vertex index (0, 1, 2, ...), got \"%s\"",
                              r->tok[0], s);
    for (k = 0; k < n; k++) x = 10 * x + (s[k] - '0');
    if (x >= limit)
        return stance_textline_fail(r, "%s: vertex index %ld out of range (%d vertices listed "
                              "above this line)", r->tok[0], x, limit);
    *v = (int)x;
    return 0;
}

static int tok_name(stance_textline_reader *r, int i, char out[STANCE_NAME_MAX])
{
    const char *why = stance_name_problem(r->tok[i]);
    if (why) return stance_textline_fail(r, "%s: name \"%s\" %s", r->tok[0], r->tok[i], why);
    memcpy(out, r->tok[i], strlen(r->tok[i]) + 1);
    return 0;
}

int stance_mesh_sibling_path(char *out, size_t len, const char *path, const char *file)
{
    const char *slash = strrchr(path, '/');
    int k;
    if (file[0] == '/' || !slash) k = snprintf(out, len, "%s", file);
    else k = snprintf(out, len, "%.*s/%s", (int)(slash - path), path, file);
    return (k < 0 || (size_t)k >= len) ? -1 : 0;
}

/* ------------------------------------------------------------------ geometry helpers */

/* twice the area vector of triangle (a, b, c) */
static void tri_cross(const double a[3], const double b[3], const double c[3], double n[3])
{
    double e1[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
    double e2[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
    stm_v3_cross(e1, e2, n);
}

static double dist2(const double a[3], const double b[3])
{
    double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
    return x * x + y * y + z * z;
}

/* NULL if face f is acceptable, else what is wrong (not a triangle of positive area) */
static const char *face_problem(const stance_mesh *m, int f)
{
    const int *t = m->face_vert[f];
    double n[3], scale, n2;
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return "repeats a vertex (zero area)";
    tri_cross(m->vert[t[0]], m->vert[t[1]], m->vert[t[2]], n);
    n2 = stm_v3_dot(n, n);
    scale = dist2(m->vert[t[0]], m->vert[t[1]]) + dist2(m->vert[t[1]], m->vert[t[2]])
            + dist2(m->vert[t[2]], m->vert[t[0]]);
    /* |2 A|^2 against the squared edge lengths: zero for collinear vertices up to rounding */
    if (!(n2 > 1e-20 * scale * scale)) return "is degenerate (zero area)";
    return NULL;
}

/* ------------------------------------------------------------------ mesh finalize */

/* node over tree-order slots [lo, hi): returns the node index */
static int build_node(stance_mesh *m, int lo, int hi)
{
    int i = m->nnode++, k, j;
    double lo3[3], hi3[3], r2 = 0.0;
    for (j = 0; j < 3; j++) { lo3[j] = HUGE_VAL; hi3[j] = -HUGE_VAL; }
    for (k = lo; k < hi; k++)
        for (j = 0; j < 3; j++) {
            double x = m->face_cen[m->ord_face[k]][j];
            if (x < lo3[j]) lo3[j] = x;
            if (x > hi3[j]) hi3[j] = x;
        }
    for (j = 0; j < 3; j++) {
        m->node_cen[i][j] = 0.5 * (lo3[j] + hi3[j]);
        m->node_half[i][j] = 0.5 * (hi3[j] - lo3[j]);
    }
    for (k = lo; k < hi; k++) {
        double e = dist2(m->face_cen[m->ord_face[k]], m->node_cen[i]);
        if (e > r2) r2 = e;
    }
    m->node_rad[i] = sqrt(r2);
    m->node_first[i] = lo;
    m->node_nface[i] = hi - lo;
    if (hi - lo <= STANCE_MESH_LEAF) {
        m->node_leaf[i] = 1;
    } else {
        /* split at the middle of the longest side of the centroids' box; if every
         * centroid falls on one side, split the slots in halves */
        int ax = 0, a = lo, b = hi - 1, mid;
        double cut;
        for (j = 1; j < 3; j++)
            if (hi3[j] - lo3[j] > hi3[ax] - lo3[ax]) ax = j;
        cut = m->node_cen[i][ax];
        while (a <= b) {
            if (m->face_cen[m->ord_face[a]][ax] < cut) a++;
            else {
                int t = m->ord_face[a];
                m->ord_face[a] = m->ord_face[b];
                m->ord_face[b] = t;
                b--;
            }
        }
        mid = a;
        if (mid == lo || mid == hi) mid = lo + (hi - lo) / 2;
        m->node_leaf[i] = 0;
        build_node(m, lo, mid);
        build_node(m, mid, hi);
    }
    m->node_skip[i] = m->nnode;
    return i;
}

int stance_mesh_finalize(stance_mesh *m, char *err, size_t errlen)
{
    int f, v, j;
    const char *why;
    if ((why = stance_name_problem(m->name)) != NULL) {
        stance_err_set(err, errlen, "mesh name \"%s\" %s", m->name, why);
        return -1;
    }
    if ((why = stance_name_problem(m->body)) != NULL) {
        stance_err_set(err, errlen, "mesh %s: body name \"%s\" %s", m->name, m->body, why);
        return -1;
    }
    if (m->nvert < 3 || m->nvert > STANCE_MESH_MAX_VERT) {
        stance_err_set(err, errlen, "mesh %s: %d vertices (expected 3 to %d)", m->name, m->nvert,
                STANCE_MESH_MAX_VERT);
        return -1;
    }
    if (m->nface < 1 || m->nface > STANCE_MESH_MAX_FACE) {
        stance_err_set(err, errlen, "mesh %s: %d faces (expected 1 to %d)", m->name, m->nface,
                STANCE_MESH_MAX_FACE);
        return -1;
    }
    m->extent = 0.0;
    for (v = 0; v < m->nvert; v++) {
        double e = 0.0;
        for (j = 0; j < 3; j++) {
            if (!isfinite(m->vert[v][j])) {
                stance_err_set(err, errlen, "mesh %s: vertex %d is not finite", m->name, v);
                return -1;
            }
            e += fabs(m->vert[v][j]);
        }
        if (e > m->extent) m->extent = e;
    }
    m->area_total = 0.0;
    for (f = 0; f < m->nface; f++) {
        const int *t = m->face_vert[f];
        double n[3];
        for (j = 0; j < 3; j++)
            if (t[j] < 0 || t[j] >= m->nvert) {
                stance_err_set(err, errlen, "mesh %s: face %d: vertex index %d out of range (%d vertices)",
                        m->name, f, t[j], m->nvert);
                return -1;
            }
        if ((why = face_problem(m, f)) != NULL) {
            stance_err_set(err, errlen, "mesh %s: face %d %s", m->name, f, why);
            return -1;
        }
        tri_cross(m->vert[t[0]], m->vert[t[1]], m->vert[t[2]], n);
        m->face_area[f] = 0.5 * sqrt(stm_v3_dot(n, n));
        for (j = 0; j < 3; j++)
            m->face_cen[f][j] = (m->vert[t[0]][j] + m->vert[t[1]][j] + m->vert[t[2]][j]) / 3.0;
        m->area_total += m->face_area[f];
    }
    for (f = 0; f < m->nface; f++) m->ord_face[f] = f;
    m->nnode = 0;
    build_node(m, 0, m->nface);
    for (f = 0; f < m->nface; f++) {
        int g = m->ord_face[f];
        m->ord_area[f] = m->face_area[g];
        m->ord_cx[f] = m->face_cen[g][0];
        m->ord_cy[f] = m->face_cen[g][1];
        m->ord_cz[f] = m->face_cen[g][2];
    }
    return 0;
}

int stance_mesh_mirror(const stance_mesh *src, const char *name, const char *body,
                       stance_mesh *dst, char *err, size_t errlen)
{
    int v, f;
    if (strlen(name) >= STANCE_NAME_MAX || strlen(body) >= STANCE_NAME_MAX) {
        stance_err_set(err, errlen, "mirror of %s: name too long (47 bytes max)", src->name);
        return -1;
    }
    if (dst == src) {
        stance_err_set(err, errlen, "mirror of %s: source and destination are the same", src->name);
        return -1;
    }
    memset(dst->name, 0, sizeof dst->name);
    memset(dst->body, 0, sizeof dst->body);
    memcpy(dst->name, name, strlen(name) + 1);
    memcpy(dst->body, body, strlen(body) + 1);
    /* the placement mirrored: location z -> -z, M R(ox, oy, oz) M = R(-ox, -oy, oz) */
    dst->place_pos[0] = src->place_pos[0];
    dst->place_pos[1] = src->place_pos[1];
    dst->place_pos[2] = -src->place_pos[2];
    dst->place_ori[0] = -src->place_ori[0];
    dst->place_ori[1] = -src->place_ori[1];
    dst->place_ori[2] = src->place_ori[2];
    dst->mirrored = 1;
    dst->nvert = src->nvert;
    for (v = 0; v < src->nvert && v < STANCE_MESH_MAX_VERT; v++) {
        dst->vert[v][0] = src->vert[v][0];
        dst->vert[v][1] = src->vert[v][1];
        dst->vert[v][2] = -src->vert[v][2];
    }
    dst->nface = src->nface;
    for (f = 0; f < src->nface && f < STANCE_MESH_MAX_FACE; f++) {
        dst->face_vert[f][0] = src->face_vert[f][0];
        dst->face_vert[f][1] = src->face_vert[f][2];
        dst->face_vert[f][2] = src->face_vert[f][1];
    }
    return stance_mesh_finalize(dst, err, errlen);
}

/* ------------------------------------------------------------------ mesh file */

/* parse one mesh file into m (raw fields); *mirror_of gets the file of a `mirror` line
 * ("" if none). Returns 0 or -1. */
static int mesh_parse(stance_textline_reader *r, stance_mesh *m, char *mirror_of, size_t mlen,
                      int *mirror_line)
{
    static const char *const xyz[3] = { "X", "Y", "Z" };
    static const char *const place_what[6] = { "X", "Y", "Z", "OX", "OY", "OZ" };
    int line_name = 0, line_body = 0, line_place = 0, line_mirror = 0, line_first = 0;
    int rc, j;
    double place[6] = { 0, 0, 0, 0, 0, 0 }, Rp[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    mirror_of[0] = '\0';
    m->nvert = 0;
    m->nface = 0;
    m->mirrored = 0;
    m->name[0] = m->body[0] = '\0';
    while ((rc = stance_textline_next(r)) == 1) {
        const char *kw = r->tok[0];
        if (strcmp(kw, "name") == 0) {
            if (stance_textline_arity(r, 1, "NAME")) return -1;
            if (line_name) return stance_textline_fail(r, "name: duplicate (first given at line %d)", line_name);
            if (tok_name(r, 1, m->name)) return -1;
            line_name = r->line;
        } else if (strcmp(kw, "body") == 0) {
            if (stance_textline_arity(r, 1, "BODY")) return -1;
            if (line_body) return stance_textline_fail(r, "body: duplicate (first given at line %d)", line_body);
            if (tok_name(r, 1, m->body)) return -1;
            line_body = r->line;
        } else if (strcmp(kw, "placement") == 0) {
            if (stance_textline_arity(r, 6, "X Y Z OX OY OZ")) return -1;
            if (line_place)
                return stance_textline_fail(r, "placement: duplicate (first given at line %d)",
                                      line_place);
            if (line_mirror)
                return stance_textline_fail(r, "placement: not allowed with mirror (line %d): the placement is mirrored from that file", line_mirror);
            if (m->nvert > 0)
                return stance_textline_fail(r, "placement: must come before the vertex lines");
            for (j = 0; j < 6; j++)
                if (stance_textline_num(r, 1 + j, place_what[j], place + j)) return -1;
            stance_rot_xyz(place + 3, Rp);   /* X-Y-Z body-fixed, as joint frames */
            line_place = r->line;
        } else if (strcmp(kw, "mirror") == 0) {
            if (stance_textline_arity(r, 1, "FILE")) return -1;
            if (line_mirror) return stance_textline_fail(r, "mirror: duplicate (first given at line %d)", line_mirror);
            if (line_place || line_first)
                return stance_textline_fail(r, "mirror: a mirrored mesh has no placement, vertex or face lines of its own");
            if (strlen(r->tok[1]) >= mlen) return stance_textline_fail(r, "mirror: file name too long");
            memcpy(mirror_of, r->tok[1], strlen(r->tok[1]) + 1);
            line_mirror = r->line;
        } else if (strcmp(kw, "vertex") == 0) {
            double x[3], y[3];
            if (stance_textline_arity(r, 3, "X Y Z")) return -1;
            if (line_mirror)
                return stance_textline_fail(r, "vertex: not allowed with mirror (line %d)", line_mirror);
            if (!line_place) return stance_textline_fail(r, "vertex: expected a placement line before the vertices");
            if (m->nface > 0)
                return stance_textline_fail(r, "vertex: vertices must all come before the faces");
            if (m->nvert >= STANCE_MESH_MAX_VERT)
                return stance_textline_fail(r, "vertex: too many vertices (%d max)",
                                      STANCE_MESH_MAX_VERT);
            for (j = 0; j < 3; j++)
                if (stance_textline_num(r, 1 + j, xyz[j], x + j)) return -1;
            stm_m3_mulv(Rp, x, y);
            for (j = 0; j < 3; j++) m->vert[m->nvert][j] = y[j] + place[j];
            m->nvert++;
            if (!line_first) line_first = r->line;
        } else if (strcmp(kw, "face") == 0) {
            const char *why;
            if (stance_textline_arity(r, 3, "I J K")) return -1;
            if (line_mirror) return stance_textline_fail(r, "face: not allowed with mirror (line %d)", line_mirror);
            if (m->nface >= STANCE_MESH_MAX_FACE)
                return stance_textline_fail(r, "face: too many faces (%d max)", STANCE_MESH_MAX_FACE);
            for (j = 0; j < 3; j++)
                if (tok_index(r, 1 + j, m->nvert, &m->face_vert[m->nface][j])) return -1;
            if ((why = face_problem(m, m->nface)) != NULL)
                return stance_textline_fail(r, "face: %s", why);
            m->nface++;
            if (!line_first) line_first = r->line;
        } else {
            return stance_textline_fail(r, "unknown keyword \"%s\" (expected name, body, placement, mirror, vertex or face)", kw);
        }
    }
    if (rc < 0) return -1;
    if (!line_name) return stance_textline_fail(r, "end of file: expected a name line");
    if (!line_body) return stance_textline_fail(r, "end of file: expected a body line");
    if (!line_mirror) {
        if (!line_place) return stance_textline_fail(r, "end of file: expected a placement line");
        if (m->nvert < 3) return stance_textline_fail(r, "end of file: expected at least 3 vertex lines, got %d", m->nvert);
        if (m->nface < 1) return stance_textline_fail(r, "end of file: expected at least 1 face line");
    }
    *mirror_line = line_mirror;
    for (j = 0; j < 3; j++) {
        m->place_pos[j] = place[j];
        m->place_ori[j] = place[3 + j];
    }
    return 0;
}

int stance_mesh_load(const char *path, stance_mesh *m, char *err, size_t errlen)
{
    stance_textline_reader r;
    char mirror_of[CT_PATHBUF], other[CT_PATHBUF];
    stance_mesh *src;
    int rc, mline = 0;
    if (stance_mesh_open_text(&r, path, err, errlen)) return -1;
    rc = mesh_parse(&r, m, mirror_of, sizeof mirror_of, &mline);
    if (rc == 0 && mirror_of[0] == '\0') {
        rc = stance_mesh_finalize(m, err, errlen);
        if (rc) {   /* prefix the file name */
            char tmp[STANCE_ERR_MAX];
            snprintf(tmp, sizeof tmp, "%s", err ? err : "");
            stance_err_set(err, errlen, "%s: %s", path, tmp);
        }
        stance_textline_close(&r);
        return rc;
    }
    if (rc) { stance_textline_close(&r); return -1; }
    /* a mirror: load the other file (which must not itself be a mirror) */
    if (stance_mesh_sibling_path(other, sizeof other, path, mirror_of)) {
        rc = stance_textline_fail_at(&r, mline, "mirror: path too long");
        stance_textline_close(&r);
        return rc;
    }
    src = malloc(sizeof *src);
    if (!src) {
        stance_err_set(err, errlen, "%s: out of memory", path);
        stance_textline_close(&r);
        return -1;
    }
    {
        stance_textline_reader r2;
        char name[STANCE_NAME_MAX], body[STANCE_NAME_MAX], mm[CT_PATHBUF], inner[STANCE_ERR_MAX];
        int mline2 = 0;
        memcpy(name, m->name, sizeof name);
        memcpy(body, m->body, sizeof body);
        inner[0] = '\0';
        rc = stance_mesh_open_text(&r2, other, inner, sizeof inner);
        if (rc == 0) {
            rc = mesh_parse(&r2, src, mm, sizeof mm, &mline2);
            if (rc == 0 && mm[0] != '\0')
                rc = stance_textline_fail_at(&r2, r2.line, "is itself a mirror (chains are not allowed)");
            if (rc == 0) rc = stance_mesh_finalize(src, inner, sizeof inner);
            if (rc == 0) rc = stance_mesh_mirror(src, name, body, m, inner, sizeof inner);
            stance_textline_close(&r2);
        }
        if (rc) stance_textline_fail_at(&r, mline, "mirror %s: %s", mirror_of, inner);
    }
    free(src);
    stance_textline_close(&r);
    return rc;
}
