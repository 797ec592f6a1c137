/* fuzz target: the optimizer's checkpoint file (stance_opt_ckpt_read of
 * src/search/checkpoint.c, declared in the search layer's private header
 * src/search/checkpoint.h). The first byte picks repairs: bit 0 recomputes the file's
 * CRC (last 4 bytes), bit 1 the inner CMA-ES blob's CRC and bit 2 its length field
 * (where the header's history count places the blob). lambda and the settings hash are
 * taken from the input's own header (lambda clamped to 2..64), so the fuzzer gets past
 * those checks; the dimension is STANCE_OPT_DIM as in stance_optimize. */
#include "stance/base/error.h"
#include "stance/search/cmaes.h"
#include "search/checkpoint.h"

#include "fuzz.h"
#include "fuzz_crc.h"

static const char *const names[] = { "checkpoint.bin" };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[STANCE_ERR_MAX], path[512];
    stance_cmaes_opts o;
    stance_cmaes *es;
    stance_opt_state st;
    uint8_t *b;
    size_t len;
    int lambda = 18, mode;
    uint64_t hash = 0;
    if (size < 1) return 0;
    mode = data[0];
    len = size - 1;
    b = malloc(len ? len : 1);
    if (!b) return 0;
    if (len) memcpy(b, data + 1, len);
    if (len >= 28) {
        uint32_t l = fuzz_get32(b + 16);
        lambda = l < 2 ? 2 : l > 64 ? 64 : (int)l;
        hash = fuzz_get64(b + 20);
    }
    if (len >= 264) {
        /* the inner blob: after the header (256 bytes), ngen history rows of 56 bytes
         * and its u64 length */
        uint64_t ngen = fuzz_get32(b + 28), off = 256 + 56 * ngen + 8;
        if (off + 32 <= len - 4) {
            if (mode & 4) fuzz_put64(b + 256 + 56 * ngen, (uint64_t)(len - 4 - off));
            fuzz_fix_cmaes_blob(b + off, len - 4 - off, (mode & 2 ? 1 : 0) | (mode & 4 ? 2 : 0));
        }
    }
    if ((mode & 1) && len >= 4) fuzz_put32(b + len - 4, fuzz_crc32(b, len - 4));
    fuzz_dir(names, 1);
    fuzz_write(names[0], b, len, path, sizeof path);
    free(b);

    stance_cmaes_opts_default(&o);
    o.lambda = lambda;
    es = stance_cmaes_create(STANCE_OPT_DIM, NULL, &o, err, sizeof err);
    if (!es) abort();
    memset(&st, 0, sizeof st);
    err[0] = '\0';
    if (stance_opt_ckpt_read(path, &st, hash, lambda, es, err, sizeof err) != 0) fuzz_check_msg(err);
    free(st.hist);
    stance_cmaes_free(es);
    return 0;
}
