/* fuzz target: a CMA-ES checkpoint blob (stance_cmaes_create_from_blob, which runs
 * stance_cmaes_blob_info and stance_cmaes_restore, src/search/cmaes.c). The first byte picks
 * the repairs of fuzz_fix_cmaes_blob (bit 0: CRC, bit 1: length field), the rest is the
 * blob. A restored optimizer then runs one generation (ask, tell) on a sphere: a blob
 * the loader accepts must not crash the optimizer either. */
#include "fuzz.h"
#include "fuzz_crc.h"
#include "stance/search/cmaes.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[STANCE_ERR_MAX];
    stance_cmaes *es;
    uint8_t *b;
    size_t len;
    if (size < 1) return 0;
    len = size - 1;
    b = malloc(len ? len : 1);
    if (!b) return 0;
    if (len) memcpy(b, data + 1, len);
    fuzz_fix_cmaes_blob(b, len, data[0]);
    err[0] = '\0';
    es = stance_cmaes_create_from_blob(b, len, err, sizeof err);
    if (!es) {
        fuzz_check_msg(err);
    } else {
        int n = stance_cmaes_dim(es), lam = stance_cmaes_lambda(es), k, i;
        double *x = malloc((size_t)n * (size_t)lam * sizeof *x), *f = malloc((size_t)lam * sizeof *f);
        if (x && f && stance_cmaes_ask(es, x) == STANCE_CMAES_OK) {
            for (k = 0; k < lam; k++) {
                f[k] = 0;
                for (i = 0; i < n; i++) f[k] += x[k * n + i] * x[k * n + i];
            }
            (void)stance_cmaes_tell(es, f);
        }
        free(x);
        free(f);
        stance_cmaes_free(es);
    }
    free(b);
    return 0;
}
