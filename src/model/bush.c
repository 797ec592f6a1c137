/* stance — a model's bushings as parameters (include/stance/model/model.h): the names of
 * their expressions and variables, the compilation of an expression into the model's
 * program arrays, and the checks and derived fields of stance_model_finalize. The force
 * itself is src/dynamics/bushing.c. */
#include "stance/base/error.h"
#include "stance/math/expr.h"
#include "stance/math/spatial.h"
#include "stance/model/model.h"
#include "model/model_internal.h"

#include <math.h>
#include <string.h>

const char *const stance_bush_var[6] = { "theta_x", "theta_y", "theta_z",
                                         "delta_x", "delta_y", "delta_z" };

const char *const stance_bush_expr_name[6] = { "Mx", "My", "Mz", "Fx", "Fy", "Fz" };

int stance_bush_compile(stance_model *m, int k, int e, int *pos, char *why, size_t whylen)
{
    int n;
    if (stance_expr_compile(m->bush_expr[k][e], -1, stance_bush_var, 6, m->exop_code + m->nexop,
                            m->exop_val + m->nexop, STANCE_MAX_EXOP - m->nexop, &n, pos, why,
                            whylen))
        return -1;
    m->bush_exadr[k][e] = m->nexop;
    m->bush_exlen[k][e] = n;
    m->nexop += n;
    return 0;
}

/* a bushing's values: finite frames, finite non-negative stiffness (linear; 0 for an
 * expression one) and damping */
static const char *values_problem(const stance_model *m, int k)
{
    int i, j;
    for (j = 0; j < 2; j++)
        for (i = 0; i < 3; i++)
            if (!isfinite(m->bush_pos[k][j][i]) || !isfinite(m->bush_ori[k][j][i]))
                return "its frames must be finite";
    for (i = 0; i < 6; i++) {
        if (!(m->bush_k[k][i] >= 0.0) || !isfinite(m->bush_k[k][i]))
            return "its stiffnesses must be finite and >= 0";
        if (m->bush_type[k] == STANCE_BUSH_EXPRESSION && m->bush_k[k][i] != 0.0)
            return "an expression bushing has no stiffness (0)";
        if (!(m->bush_c[k][i] >= 0.0) || !isfinite(m->bush_c[k][i]))
            return "its damping must be finite and >= 0";
    }
    return NULL;
}

int stance_bush_finalize(stance_model *m, char *err, size_t errlen)
{
    int k, e, j;
    m->nexop = 0;
    for (k = 0; k < m->nbush; k++) {
        const char *nm = m->bush_name[k], *why = stance_model_name_problem(nm);
        if (why) {
            stance_err_set(err, errlen, "bushing %d name \"%s\" %s", k, nm, why);
            return -1;
        }
        if (stance_bush_index(m, nm) != k) {
            stance_err_set(err, errlen, "bushing %s: duplicate name", nm);
            return -1;
        }
        if (m->bush_type[k] != STANCE_BUSH_LINEAR && m->bush_type[k] != STANCE_BUSH_EXPRESSION) {
            stance_err_set(err, errlen, "bushing %s: unknown type %d", nm, m->bush_type[k]);
            return -1;
        }
        for (j = 0; j < 2; j++)
            if (m->bush_body[k][j] < 0 || m->bush_body[k][j] >= m->nbody) {
                stance_err_set(err, errlen, "bushing %s: body %d of frame %d does not exist", nm,
                               m->bush_body[k][j], j + 1);
                return -1;
            }
        if (m->bush_body[k][0] == m->bush_body[k][1]) {
            stance_err_set(err, errlen, "bushing %s: both frames are on body %s", nm,
                           m->body_name[m->bush_body[k][0]]);
            return -1;
        }
        if ((why = values_problem(m, k)) != NULL) {
            stance_err_set(err, errlen, "bushing %s: %s", nm, why);
            return -1;
        }
        for (j = 0; j < 2; j++) stance_rot_xyz(m->bush_ori[k][j], m->bush_rot[k][j]);
        for (e = 0; e < 6; e++) {
            char msg[200];
            int pos;
            m->bush_exadr[k][e] = m->nexop;
            m->bush_exlen[k][e] = 0;
            if (m->bush_type[k] == STANCE_BUSH_LINEAR) {
                if (m->bush_expr[k][e][0]) {
                    stance_err_set(err, errlen, "bushing %s: a linear bushing has no expressions", nm);
                    return -1;
                }
                continue;
            }
            if (!memchr(m->bush_expr[k][e], '\0', STANCE_BUSH_EXPR)) {
                stance_err_set(err, errlen, "bushing %s: %s expression longer than %d bytes", nm,
                               stance_bush_expr_name[e], STANCE_BUSH_EXPR - 1);
                return -1;
            }
            if (stance_bush_compile(m, k, e, &pos, msg, sizeof msg)) {
                stance_err_set(err, errlen, "bushing %s: %s expression \"%s\": character %d: %s", nm,
                               stance_bush_expr_name[e], m->bush_expr[k][e], pos, msg);
                return -1;
            }
        }
    }
    return 0;
}
