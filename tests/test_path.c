/* Tests of the muscle paths of the 70-muscle model against independent computations:
 * every moment arm vs the central difference of L^MT over every free coordinate at
 * several poses (both sides of conditional-point switches included), dL/dt vs the
 * difference quotient along a trajectory, the generalized force of a tension (body
 * forces through RNEA + moving-point terms) vs tension x moment arm, virtual power
 * -T dL/dt, the length jump at a conditional point's switch vs the geometry, and the
 * lengths vs a straightforward sum of segment lengths, bit for bit. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "rand.h"
#include "paths.h"
#include "stance/model/function.h"
#include "stance/muscle/path.h"

#define MODEL70 "params/model/gait2392_70"

/* a standing-range pose: joints within ±0.4 rad of default (clipped to range) */
static void random_pose(const stance_model *m, stance_data *d, unsigned long long *s)
{
    int k;
    stance_data_init(m, d);
    for (k = 0; k < m->nq; k++) {
        int c = m->dof_coord[k];
        if (m->coord_type[c] == STANCE_COORD_ROTATIONAL) {
            double v = m->coord_default[c] + tr_uniform(s, -0.6, 0.6);
            if (v < m->coord_range[c][0]) v = m->coord_range[c][0] + 0.01;
            if (v > m->coord_range[c][1]) v = m->coord_range[c][1] - 0.01;
            d->q[k] = v;
        }
        d->qd[k] = tr_uniform(s, -2, 2);
    }
}

/* the largest |moment arm - (-dL/dq)| over all muscles and free coordinates */
static double moment_arm_error(const stance_model *m, stance_data *d)
{
    stance_data *e = malloc(sizeof *e);
    double worst = 0, h = 1e-7;
    int i, k;
    memcpy(e, d, sizeof *e);
    stance_kinematics(m, d);
    for (i = 0; i < m->nmtu; i++) {
        double gen[STANCE_MAX_COORD] = { 0 };
        stance_path_length(m, d, i, NULL, gen);
        for (k = 0; k < m->nq; k++) {
            double lp, lm, fd;
            memcpy(e->q, d->q, sizeof e->q);
            e->q[k] += h;
            lp = tp_length_at(m, e, i);
            e->q[k] -= 2 * h;
            lm = tp_length_at(m, e, i);
            fd = -(lp - lm) / (2 * h);
            if (fabs(fd - gen[k]) > worst) worst = fabs(fd - gen[k]);
        }
    }
    free(e);
    return worst;
}

static void test_moment_arms(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d);
    unsigned long long s = 2024;
    double worst = 0, w;
    int t;
    stance_data_init(m, d);
    worst = moment_arm_error(m, d);
    for (t = 0; t < 6; t++) {
        random_pose(m, d, &s);
        w = moment_arm_error(m, d);
        if (w > worst) worst = w;
    }
    /* both sides of every conditional point's switch */
    {
        int k;
        for (k = 0; k < m->npath; k++) {
            int c, side;
            if (m->path_type[k] != STANCE_PATH_CONDITIONAL) continue;
            c = m->path_coord[k];
            if (m->coord_dof[c] < 0) continue;
            for (side = 0; side < 4; side++) {
                double edge = m->path_range[k][side / 2];
                double q = edge + ((side % 2) ? 0.01 : -0.01);
                if (q < m->coord_range[c][0] || q > m->coord_range[c][1]) continue;
                stance_data_init(m, d);
                d->q[m->coord_dof[c]] = q;
                w = moment_arm_error(m, d);
                if (w > worst) worst = w;
            }
        }
    }
    CHECK_MSG(worst < 1e-7, "moment arm vs -dL/dq (central difference): %.3g m", worst);
    printf("  moment arms vs central differences, all %d muscles x %d dof: max error %.2e m\n",
           m->nmtu, m->nq, worst);
    free(d);
}

static void test_speed_and_forces(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d), *e = calloc(1, sizeof *e);
    unsigned long long s = 11;
    double worst_v = 0, worst_f = 0, worst_p = 0, h = 1e-6;
    int t, i, k;
    for (t = 0; t < 5; t++) {
        random_pose(m, d, &s);
        stance_kinematics(m, d);
        for (i = 0; i < m->nmtu; i++) {
            double v, lp, lm, gen[STANCE_MAX_COORD] = { 0 }, arm[STANCE_MAX_COORD] = { 0 };
            double tau0[STANCE_MAX_COORD], tau1[STANCE_MAX_COORD], qdd[STANCE_MAX_COORD] = { 0 };
            double T = 100.0 + i, power = 0;
            stance_path_length(m, d, i, &v, arm);
            /* dL/dt vs difference along q(t) = q + t qd */
            memcpy(e, d, sizeof *e);
            for (k = 0; k < m->nq; k++) e->q[k] = d->q[k] + h * d->qd[k];
            lp = tp_length_at(m, e, i);
            for (k = 0; k < m->nq; k++) e->q[k] = d->q[k] - h * d->qd[k];
            lm = tp_length_at(m, e, i);
            if (fabs((lp - lm) / (2 * h) - v) > worst_v) worst_v = fabs((lp - lm) / (2 * h) - v);
            /* generalized force of tension T: J^T fbody (RNEA difference) + moving terms */
            memcpy(e, d, sizeof *e);
            memset(e->fext, 0, sizeof e->fext);
            stance_rnea(m, e, qdd, tau0);
            stance_path_apply(m, e, i, T, e->fext, gen);
            stance_rnea(m, e, qdd, tau1);
            for (k = 0; k < m->nq; k++) {
                double g = (tau0[k] - tau1[k]) + gen[k];
                if (fabs(g - T * arm[k]) > worst_f) worst_f = fabs(g - T * arm[k]);
                power += g * d->qd[k];
            }
            if (fabs(power + T * v) > worst_p) worst_p = fabs(power + T * v);
        }
    }
    CHECK_MSG(worst_v < 1e-8, "dL/dt vs difference quotient: %.3g m/s", worst_v);
    CHECK_MSG(worst_f < 1e-8, "generalized force vs tension x moment arm: %.3g N m", worst_f);
    CHECK_MSG(worst_p < 1e-7, "virtual power vs -T dL/dt: %.3g W", worst_p);
    printf("  dL/dt %.1e m/s, generalized force %.1e N m, power %.1e W (max errors)\n",
           worst_v, worst_f, worst_p);
    free(d);
    free(e);
}

/* the length jump where a conditional point switches equals the detour through it */
static void test_switch_jump(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d);
    int k, tested = 0;
    double worst = 0, biggest = 0;
    for (k = 0; k < m->npath; k++) {
        int i, c, j, side;
        if (m->path_type[k] != STANCE_PATH_CONDITIONAL) continue;
        c = m->path_coord[k];
        if (m->coord_dof[c] < 0) continue;
        for (i = 0; i < m->nmtu; i++)
            if (k >= m->mtu_pathadr[i] && k < m->mtu_pathadr[i] + m->mtu_npath[i]) break;
        for (side = 0; side < 2; side++) {
            double edge = m->path_range[k][side] + (side ? 1e-5 : -1e-5), eps = 1e-9;
            double lin, lout, pc[3], pprev[3], pnext[3], detour;
            int prev = -1, next = -1;
            if (edge <= m->coord_range[c][0] || edge >= m->coord_range[c][1]) continue;
            stance_data_init(m, d);
            d->q[m->coord_dof[c]] = side ? edge - eps : edge + eps;   /* inside */
            lin = tp_length_at(m, d, i);
            d->q[m->coord_dof[c]] = side ? edge + eps : edge - eps;   /* outside */
            lout = tp_length_at(m, d, i);
            /* neighbours active at the edge (the point itself is inactive outside) */
            for (j = k - 1; j >= m->mtu_pathadr[i]; j--)
                if (stance_path_point_active(m, d, j)) { prev = j; break; }
            for (j = k + 1; j < m->mtu_pathadr[i] + m->mtu_npath[i]; j++)
                if (stance_path_point_active(m, d, j)) { next = j; break; }
            /* neighbours that are moving points: their location is checked elsewhere */
            if (prev < 0 || next < 0) continue;
            if (m->path_type[prev] == STANCE_PATH_MOVING || m->path_type[next] == STANCE_PATH_MOVING) continue;
            stance_point_pos(m, d, m->path_body[k], m->path_pos[k], pc);
            stance_point_pos(m, d, m->path_body[prev], m->path_pos[prev], pprev);
            stance_point_pos(m, d, m->path_body[next], m->path_pos[next], pnext);
            detour = sqrt((pc[0] - pprev[0]) * (pc[0] - pprev[0]) + (pc[1] - pprev[1]) * (pc[1] - pprev[1]) + (pc[2] - pprev[2]) * (pc[2] - pprev[2]))
                   + sqrt((pnext[0] - pc[0]) * (pnext[0] - pc[0]) + (pnext[1] - pc[1]) * (pnext[1] - pc[1]) + (pnext[2] - pc[2]) * (pnext[2] - pc[2]))
                   - sqrt((pnext[0] - pprev[0]) * (pnext[0] - pprev[0]) + (pnext[1] - pprev[1]) * (pnext[1] - pprev[1]) + (pnext[2] - pprev[2]) * (pnext[2] - pprev[2]));
            if (fabs((lin - lout) - detour) > worst) worst = fabs((lin - lout) - detour);
            if (fabs(lin - lout) > biggest) biggest = fabs(lin - lout);
            tested++;
        }
    }
    CHECK_MSG(tested > 0, "no conditional switch tested");
    CHECK_MSG(worst < 1e-7, "length jump at a switch vs detour through the point: %.3g m", worst);
    printf("  %d conditional switches: length jump = detour through the point within %.1e m; "
           "largest jump %.2e m\n", tested, worst, biggest);
    free(d);
}

/* the all-muscles pass with cached geometry equals the per-muscle functions */
static void test_cached_geometry(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d);
    stance_path_geom *g = malloc(sizeof *g);
    double lmt[STANCE_MAX_MTU], vmt[STANCE_MAX_MTU], T[STANCE_MAX_MTU];
    double f1[STANCE_MAX_BODY][6], f2[STANCE_MAX_BODY][6], g1[STANCE_MAX_COORD], g2[STANCE_MAX_COORD];
    double worst = 0;
    unsigned long long s = 5150;
    int t, i, k, b;
    for (t = 0; t < 4; t++) {
        random_pose(m, d, &s);
        stance_kinematics(m, d);
        stance_paths_eval(m, d, g, lmt, vmt);
        memset(f1, 0, sizeof f1); memset(f2, 0, sizeof f2);
        memset(g1, 0, sizeof g1); memset(g2, 0, sizeof g2);
        for (i = 0; i < m->nmtu; i++) {
            double v, L = stance_path_length(m, d, i, &v, NULL);
            if (fabs(L - lmt[i]) > worst) worst = fabs(L - lmt[i]);
            if (fabs(v - vmt[i]) > worst) worst = fabs(v - vmt[i]);
            T[i] = tr_uniform(&s, 0, 2000);
            stance_path_apply(m, d, i, T[i], f1, g1);
        }
        stance_paths_apply(m, g, T, f2, g2);
        for (b = 0; b < m->nbody; b++)
            for (k = 0; k < 6; k++)
                if (fabs(f1[b][k] - f2[b][k]) > worst) worst = fabs(f1[b][k] - f2[b][k]);
        for (k = 0; k < m->nq; k++)
            if (fabs(g1[k] - g2[k]) > worst) worst = fabs(g1[k] - g2[k]);
    }
    CHECK_MSG(worst < 1e-9, "cached geometry vs per-muscle paths: %.3g", worst);
    free(g);
    free(d);
}

/* the length of muscle i's straight path written out here: its active points (a moving
 * point's location from its functions at the coordinate clamped to its range), each
 * placed by stance_point_pos, the segments' Euclidean lengths added in path order */
static double ref_plain_length(const stance_model *m, const stance_data *d, int i)
{
    double prev[3] = { 0, 0, 0 }, L = 0;
    int k, n = 0;
    for (k = m->mtu_pathadr[i]; k < m->mtu_pathadr[i] + m->mtu_npath[i]; k++) {
        double local[3], pos[3], dx, dy, dz;
        int a;
        if (!stance_path_point_active(m, d, k)) continue;
        for (a = 0; a < 3; a++) {
            if (m->path_type[k] != STANCE_PATH_MOVING) {
                local[a] = m->path_pos[k][a];
            } else {
                int c = m->path_mcoord[k][a];
                double q = d->coord_q[c];
                if (q < m->coord_range[c][0]) q = m->coord_range[c][0];
                if (q > m->coord_range[c][1]) q = m->coord_range[c][1];
                local[a] = stance_fn_eval(m, m->path_mfunc[k][a], q, NULL, NULL);
            }
        }
        stance_point_pos(m, d, m->path_body[k], local, pos);
        if (n++ > 0) {
            dx = pos[0] - prev[0];
            dy = pos[1] - prev[1];
            dz = pos[2] - prev[2];
            L += sqrt(dx * dx + dy * dy + dz * dz);
        }
        memcpy(prev, pos, sizeof prev);
    }
    return L;
}

/* the paths' lengths (one muscle's, and all of them as the simulation takes them) are
 * the straightforward computation above, bit for bit, at random poses */
static void test_plain_length(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d);
    stance_path_geom *g = malloc(sizeof *g);
    double lmt[STANCE_MAX_MTU], vmt[STANCE_MAX_MTU];
    unsigned long long s = 7301;
    int t, i, same = 1, compared = 0, moving = 0, k;
    for (k = 0; k < m->npath; k++) moving += m->path_type[k] == STANCE_PATH_MOVING;
    for (t = 0; t < 20; t++) {
        random_pose(m, d, &s);
        stance_kinematics(m, d);
        stance_paths_eval(m, d, g, lmt, vmt);
        for (i = 0; i < m->nmtu; i++) {
            double ref, L;
            if (m->mtu_nwrap[i]) continue;
            ref = ref_plain_length(m, d, i);
            L = stance_path_length(m, d, i, NULL, NULL);
            same &= memcmp(&ref, &L, sizeof L) == 0 && memcmp(&ref, &lmt[i], sizeof L) == 0;
            compared++;
        }
    }
    CHECK_MSG(same, "path lengths differ from the straightforward sum in their bits");
    CHECK_MSG(compared == 20 * m->nmtu && moving > 0, "%d lengths compared, %d moving points",
              compared, moving);
    free(g);
    free(d);
}

int main(void)
{
    char err[STANCE_ERR_MAX];
    stance_model *m = stance_model_load(MODEL70, err, sizeof err);
    CHECK_MSG(m != NULL, "%s", err);
    if (m) {
        CHECK(m->nmtu == 70);
        test_moment_arms(m);
        test_speed_and_forces(m);
        test_switch_jump(m);
        test_cached_geometry(m);
        test_plain_length(m);
        stance_model_free(m);
    }
    return check_report("test_path");
}
