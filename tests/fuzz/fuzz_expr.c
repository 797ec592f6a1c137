/* fuzz target: a bushing expression (stance_expr_compile and stance_expr_eval,
 * src/math/expr.c). A refused text must name a character inside it and a reason; an
 * accepted one must compile again to the same program, fit its capacity, and evaluate
 * at a few points without reading outside its program or stack. */
#include "fuzz.h"
#include "stance/math/expr.h"

#define CAP 256

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const var[6] = { "theta_x", "theta_y", "theta_z", "delta_x", "delta_y", "delta_z" };
    static const double at[3][6] = { { 0, 0, 0, 0, 0, 0 }, { 0.3, -0.2, 1.1, 0.01, -0.02, 0.5 },
                                     { -1e3, 2.5, -0.7, 1e-9, 4, -8 } };
    int code[CAP], code2[CAP], n = -1, n2 = -1, pos = -1, pos2 = -1, k;
    double val[CAP], val2[CAP];
    char why[200], why2[200];
    const int len = size > 4096 ? 4096 : (int)size;
    const char *s = (const char *)data;
    if (stance_expr_compile(s, len, var, 6, code, val, CAP, &n, &pos, why, sizeof why)) {
        if (pos < 1 || pos > (len > 0 ? len : 1) || !why[0] || n != 0) abort();
        return 0;
    }
    if (n < 1 || n > CAP || pos != 0) abort();
    if (stance_expr_compile(s, len, var, 6, code2, val2, CAP, &n2, &pos2, why2, sizeof why2) || n2 != n
        || memcmp(code, code2, (size_t)n * sizeof *code) || memcmp(val, val2, (size_t)n * sizeof *val))
        abort();
    for (k = 0; k < 3; k++) (void)stance_expr_eval(code, val, n, at[k]);
    return 0;
}
