/* stance — the initial standing posture (include/stance/sim/posture.h). */
#include "stance/base/consts.h"
#include "stance/base/file.h"
#include "stance/sim/posture.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/dynamics/dynamics.h"
#include "stance/io/textline.h"


void stance_posture_spec_default(stance_posture_spec *spec)
{
    spec->hip_flexion = 4.0 * STANCE_DEG;
    spec->knee_angle = -4.0 * STANCE_DEG;
    spec->lumbar_extension = 0.0;
    spec->com_ahead = 0.045;
    spec->floor_y = 0.0;
}

/* dof of coordinate NAME, -1 if absent or locked */
static int dof(const stance_model *m, const char *name)
{
    int c = stance_coord_index(m, name);
    return c < 0 ? -1 : m->coord_dof[c];
}

typedef struct {
    int tilt, ty, hip[2], knee[2], ankle[2], sub[2], lumbar;
    int calcn[2], talus[2];
} posture_dofs;

static int find_dofs(const stance_model *m, posture_dofs *p, char *err, size_t errlen)
{
    static const char *const side[2] = { "r", "l" };
    char n[64];
    int s;
    p->tilt = dof(m, "pelvis_tilt");
    p->ty = dof(m, "pelvis_ty");
    p->lumbar = dof(m, "lumbar_extension");
    for (s = 0; s < 2; s++) {
        snprintf(n, sizeof n, "hip_flexion_%s", side[s]); p->hip[s] = dof(m, n);
        snprintf(n, sizeof n, "knee_angle_%s", side[s]); p->knee[s] = dof(m, n);
        snprintf(n, sizeof n, "ankle_angle_%s", side[s]); p->ankle[s] = dof(m, n);
        snprintf(n, sizeof n, "subtalar_angle_%s", side[s]); p->sub[s] = dof(m, n);
        snprintf(n, sizeof n, "calcn_%s", side[s]); p->calcn[s] = stance_body_index(m, n);
        snprintf(n, sizeof n, "talus_%s", side[s]); p->talus[s] = stance_body_index(m, n);
        if (p->hip[s] < 0 || p->knee[s] < 0 || p->ankle[s] < 0 || p->sub[s] < 0 ||
            p->calcn[s] < 0 || p->talus[s] < 0) {
            snprintf(err, errlen, "posture: the model needs free hip_flexion, knee_angle, "
                     "ankle_angle, subtalar_angle and bodies calcn, talus on side %s", side[s]);
            return -1;
        }
    }
    if (p->tilt < 0 || p->ty < 0 || p->lumbar < 0) {
        snprintf(err, errlen, "posture: the model needs free pelvis_tilt, pelvis_ty, lumbar_extension");
        return -1;
    }
    return 0;
}

/* residuals at q: right calcaneus forward and lateral axes' heights, mass center ahead */
static void residual(const stance_model *m, stance_data *d, const posture_dofs *p,
                     const double *q, double com_ahead, double r[3])
{
    const double *R;
    double com[3], vcom[3];
    memcpy(d->q, q, (size_t)m->nq * sizeof *q);
    memset(d->qd, 0, sizeof d->qd);
    stance_kinematics(m, d);
    R = d->xmat[p->calcn[0]];
    stance_com(m, d, com, vcom);
    r[0] = R[3];   /* y component of the calcaneus x axis: pitch */
    r[1] = R[5];   /* y component of its z axis: roll           */
    r[2] = com[0] - 0.5 * (d->xpos[p->talus[0]][0] + d->xpos[p->talus[1]][0]) - com_ahead;
}

static void set_unknowns(const posture_dofs *p, double *q, const double x[3])
{
    int s;
    q[p->tilt] = x[0];
    for (s = 0; s < 2; s++) {
        q[p->ankle[s]] = x[1];
        q[p->sub[s]] = x[2];
    }
}

/* solve 3x3 J dx = -r by Cramer's rule; -1 if singular */
static int solve3(const double J[3][3], const double r[3], double dx[3])
{
    double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1])
               - J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0])
               + J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
    int c, i, j;
    if (!(fabs(det) > 1e-300)) return -1;
    for (c = 0; c < 3; c++) {
        double A[3][3];
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) A[i][j] = (j == c) ? -r[i] : J[i][j];
        dx[c] = (A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1])
               - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0])
               + A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0])) / det;
    }
    return 0;
}

/* vertical floor force on both feet at rest, and the faces in contact */
static double floor_force(const stance_model *m, const stance_contact *c, stance_data *d,
                          const double *q, double floor_y, int *faces, double sx[2],
                          double *cop_x)
{
    stance_plane pl;
    stance_contact_stats st;
    double fy = 0;
    int k;
    memset(&pl, 0, sizeof pl);
    pl.pos[1] = floor_y;
    memcpy(d->q, q, (size_t)m->nq * sizeof *q);
    memset(d->qd, 0, sizeof d->qd);
    stance_kinematics(m, d);
    memset(d->fext, 0, sizeof d->fext);
    stance_contact_apply(m, c, &pl, d, &st);
    {
        double mz = 0.0;
        for (k = 0; k < m->nbody; k++) {
            fy += d->fext[k][4];
            mz += d->fext[k][2];
        }
        /* a vertical force F_y at (x, y, z) has moment x F_y about the ground Z axis;
         * friction is zero at rest */
        if (cop_x) *cop_x = fy > 0 ? mz / fy : 0.0;
    }
    if (faces) *faces = st.contact;
    if (sx) {
        /* fore-aft extent of the faces whose centroid is below the floor */
        int mi, f;
        sx[0] = INFINITY;
        sx[1] = -INFINITY;
        for (mi = 0; mi < c->nmesh; mi++) {
            const stance_mesh *me = &c->mesh[mi];
            int b = stance_body_index(m, me->body);
            for (f = 0; f < me->nface; f++) {
                double pos[3];
                stance_point_pos(m, d, b, me->face_cen[f], pos);
                if (pos[1] < floor_y) {
                    if (pos[0] < sx[0]) sx[0] = pos[0];
                    if (pos[0] > sx[1]) sx[1] = pos[0];
                }
            }
        }
    }
    return fy;
}

/* (F_y - W, x_cop - x_com) at rest */
static void balance_residual(const stance_model *m, const stance_contact *c, stance_data *d,
                             const double *q, double floor_y, double weight, double r[2])
{
    double cop, com[3], vcom[3];
    double fy = floor_force(m, c, d, q, floor_y, NULL, NULL, &cop);
    stance_com(m, d, com, vcom);
    r[0] = fy - weight;
    r[1] = cop - com[0];
}

int stance_posture_find(const stance_model *m, const stance_contact *c,
                        const stance_posture_spec *spec, double *q,
                        stance_posture_report *rep, char *err, size_t errlen)
{
    stance_data *d = calloc(1, sizeof *d);
    posture_dofs p;
    double x[3] = { 0, 0, 0 }, r[3], com[3], vcom[3], lo, hi, weight, mass;
    int it, s, k;
    if (!d) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    memset(rep, 0, sizeof *rep);
    if (find_dofs(m, &p, err, errlen)) { free(d); return -1; }
    stance_data_init(m, d);
    memcpy(q, d->q, (size_t)m->nq * sizeof *q);
    q[p.lumbar] = spec->lumbar_extension;
    for (s = 0; s < 2; s++) {
        q[p.hip[s]] = spec->hip_flexion;
        q[p.knee[s]] = spec->knee_angle;
    }
    /* feet flat and the mass center ahead of the ankles */
    for (it = 0; it < 50; it++) {
        double J[3][3], dx[3], h = 1e-7;
        set_unknowns(&p, q, x);
        residual(m, d, &p, q, spec->com_ahead, r);
        rep->residual = fmax(fabs(r[0]), fmax(fabs(r[1]), fabs(r[2])));
        if (rep->residual < 1e-12) break;
        for (k = 0; k < 3; k++) {
            double xp[3] = { x[0], x[1], x[2] }, rp[3];
            int i;
            xp[k] += h;
            set_unknowns(&p, q, xp);
            residual(m, d, &p, q, spec->com_ahead, rp);
            for (i = 0; i < 3; i++) J[i][k] = (rp[i] - r[i]) / h;
        }
        if (solve3((const double (*)[3])J, r, dx)) {
            snprintf(err, errlen, "posture: the flat-foot conditions are singular at this pose");
            free(d);
            return -1;
        }
        for (k = 0; k < 3; k++) x[k] += dx[k];
    }
    rep->iterations = it;
    set_unknowns(&p, q, x);
    if (rep->residual > 1e-9) {
        snprintf(err, errlen, "posture: Newton did not converge (residual %.3g)", rep->residual);
        free(d);
        return -1;
    }
    /* the pelvis height at which the feet carry the weight at rest */
    mass = stance_com(m, d, com, vcom);
    weight = -mass * m->gravity[1];
    hi = q[p.ty];
    while (floor_force(m, c, d, q, spec->floor_y, NULL, NULL, NULL) > 0 && hi < 5.0) {
        hi += 0.05;
        q[p.ty] = hi;
    }
    lo = hi;
    for (k = 0; k < 200; k++) {
        q[p.ty] = lo;
        if (floor_force(m, c, d, q, spec->floor_y, NULL, NULL, NULL) > weight) break;
        lo -= 0.005;
    }
    if (k == 200) {
        snprintf(err, errlen, "posture: no pelvis height carries the body weight");
        free(d);
        return -1;
    }
    for (k = 0; k < 100 && hi - lo > 1e-13; k++) {
        double mid = 0.5 * (lo + hi);
        q[p.ty] = mid;
        if (floor_force(m, c, d, q, spec->floor_y, NULL, NULL, NULL) > weight) lo = mid; else hi = mid;
    }
    q[p.ty] = 0.5 * (lo + hi);
    /* static balance: with the joints held, pelvis height and tilt (the whole body
     * rocking on the feet) such that the floor carries the weight and its centre of
     * pressure is under the mass center: Newton on (ty, tilt), residuals
     * (F_y - W, x_cop - x_com) */
    for (it = 0; it < 40; it++) {
        double r2[2], J2[2][2], det, x2[2] = { q[p.ty], q[p.tilt] }, hh[2] = { 1e-7, 1e-7 };
        int j;
        balance_residual(m, c, d, q, spec->floor_y, weight, r2);
        rep->balance_residual = fmax(fabs(r2[0]) / weight, fabs(r2[1]));
        if (fabs(r2[0]) < 1e-9 * weight && fabs(r2[1]) < 1e-10) break;
        for (j = 0; j < 2; j++) {
            double rp[2];
            if (j == 0) q[p.ty] += hh[0]; else q[p.tilt] += hh[1];
            balance_residual(m, c, d, q, spec->floor_y, weight, rp);
            J2[0][j] = (rp[0] - r2[0]) / hh[j];
            J2[1][j] = (rp[1] - r2[1]) / hh[j];
            q[p.ty] = x2[0];
            q[p.tilt] = x2[1];
        }
        det = J2[0][0] * J2[1][1] - J2[0][1] * J2[1][0];
        if (!(fabs(det) > 0)) break;
        q[p.ty] = x2[0] - (J2[1][1] * r2[0] - J2[0][1] * r2[1]) / det;
        q[p.tilt] = x2[1] - (-J2[1][0] * r2[0] + J2[0][0] * r2[1]) / det;
    }
    rep->balance_iterations = it;
    {
        double Rc[9];
        stance_kinematics(m, d);
        memcpy(Rc, d->xmat[p.calcn[0]], sizeof Rc);
        rep->foot_pitch = atan2(Rc[3], Rc[0]);
    }
    rep->contact_force = floor_force(m, c, d, q, spec->floor_y, &rep->faces_in_contact,
                                     rep->support_x, &rep->cop_x);
    stance_com(m, d, rep->com, vcom);
    rep->com_height = rep->com[1] - spec->floor_y;
    for (k = 0; k < 3; k++) rep->ankle_mid[k] = 0.5 * (d->xpos[p.talus[0]][k] + d->xpos[p.talus[1]][k]);
    rep->weight = weight;
    rep->mass = mass;
    free(d);
    return 0;
}

/* ------------------------------------------------------------------ files */

/* Posture files were read with fgets into a 1024-byte buffer, and the limits that came
 * with it are kept: a line of 1023 bytes or more, or one with a NUL byte before its
 * newline, is too long; a NUL byte in an unterminated last line ends that line. */
#define POSTURE_LINE_MAX 1024

static int line_too_long(const stance_textline_reader *r)
{
    int nl = r->len > 0 && r->buf[r->len - 1] == '\n';
    return r->len - (size_t)nl >= POSTURE_LINE_MAX - 1 || (nl && strlen(r->buf) != r->len);
}

/* coordinate NAME VALUE (the field widths of the scanf formats are kept too: a longer
 * token runs on into the next field) */
static int coordinate_line(stance_textline_reader *r, const stance_model *m, double *q, int *seen)
{
    char key[64], name[STANCE_NAME_MAX + 8], vbuf[64], extra[8], *end;
    double v;
    int c;
    if (sscanf(r->buf, "%63s %55s %63s %7s", key, name, vbuf, extra) != 3)
        return stance_textline_fail(r, "coordinate: expected 2 fields (coordinate NAME VALUE)");
    v = strtod(vbuf, &end);
    if (*end || !isfinite(v))
        return stance_textline_fail(r, "coordinate %s: VALUE must be a finite number, got '%s'", name,
                              vbuf);
    c = stance_coord_index(m, name);
    if (c < 0 || m->coord_dof[c] < 0)
        return stance_textline_fail(r, "coordinate '%s' is %s", name,
                              c < 0 ? "not in the model" : "locked in the model");
    if (seen[m->coord_dof[c]]++) return stance_textline_fail(r, "coordinate '%s' given twice", name);
    q[m->coord_dof[c]] = v;
    return 0;
}

/* floor_height Y */
static int floor_line(stance_textline_reader *r, double *floor_y, int *have_floor)
{
    char key[64], vbuf[64], extra[8], *end;
    double v;
    if (sscanf(r->buf, "%63s %63s %7s", key, vbuf, extra) != 2)
        return stance_textline_fail(r, "floor_height: expected 1 field (floor_height Y)");
    v = strtod(vbuf, &end);
    if (*end || !isfinite(v) || (*have_floor)++)
        return stance_textline_fail(r, "floor_height: %s",
                              *have_floor > 1 ? "given twice" : "expected a finite number");
    *floor_y = v;
    return 0;
}

/* every line of the file; a read error ends the file, as it did for fgets */
static int posture_lines(stance_textline_reader *r, const stance_model *m, double *q,
                         double *floor_y, int *seen, int *have_floor)
{
    while (stance_textline_read_line(r) > 0) {
        char *hash = strchr(r->buf, '#'), key[64];
        if (line_too_long(r)) return stance_textline_fail(r, "line too long");
        if (hash) *hash = '\0';
        if (sscanf(r->buf, "%63s", key) < 1) continue;
        if (!strcmp(key, "coordinate")) {
            if (coordinate_line(r, m, q, seen)) return -1;
        } else if (!strcmp(key, "floor_height")) {
            if (floor_line(r, floor_y, have_floor)) return -1;
        } else {
            return stance_textline_fail(r, "unknown keyword '%s' (expected coordinate or floor_height)",
                                  key);
        }
    }
    return 0;
}

int stance_posture_load(const char *path, const stance_model *m, double *q, double *floor_y,
                        char *err, size_t errlen)
{
    stance_textline_reader r;
    int seen[STANCE_MAX_COORD], k, have_floor = 0, rc;
    if (stance_textline_open(&r, path, STANCE_TL_MAXTOK, 0, err, errlen)) return -1;
    memset(seen, 0, sizeof seen);
    rc = posture_lines(&r, m, q, floor_y, seen, &have_floor);
    for (k = 0; rc == 0 && k < m->nq; k++)
        if (!seen[k])
            rc = stance_textline_fail(&r, "end of file: coordinate '%s' missing (every free "
                                "coordinate is required)", m->coord_name[m->dof_coord[k]]);
    if (rc == 0 && !have_floor) rc = stance_textline_fail(&r, "end of file: floor_height missing");
    stance_textline_close(&r);
    return rc;
}

int stance_posture_write(const char *path, const stance_model *m, const double *q,
                         double floor_y, const char *const *comment, int ncomment,
                         char *err, size_t errlen)
{
    char tmp[4096];
    FILE *f;
    int k, bad = 0;
    f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen);
    if (!f) return -1;
    for (k = 0; k < ncomment; k++)
        if (fprintf(f, "# %s\n", comment[k]) < 0) bad = 1;
    if (fprintf(f, "# format: params/README.md (Posture); angles in rad, lengths in m\n") < 0) bad = 1;
    if (fprintf(f, "floor_height %.17g\n", floor_y) < 0) bad = 1;
    for (k = 0; k < m->nq; k++) {
        int c = m->dof_coord[k];
        double v = q[k];
        if (fprintf(f, "coordinate %-20s %.17g", m->coord_name[c], v) < 0) bad = 1;
        if (m->coord_type[c] == STANCE_COORD_ROTATIONAL && fprintf(f, "   # %.4f deg", v / STANCE_DEG) < 0) bad = 1;
        if (fputc('\n', f) == EOF) bad = 1;
    }
    if (bad) {
        snprintf(err, errlen, "%s: write failed: %s", path, strerror(errno));
        fclose(f);
        remove(tmp);
        return -1;
    }
    return stance_atomic_commit(f, tmp, path, err, errlen);
}
