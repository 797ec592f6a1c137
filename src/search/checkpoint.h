/* stance — the optimizer's state and its checkpoint file (private to the search layer:
 * stance_optimize writes and reads it; tests/fuzz/fuzz_checkpoint.c reads it).
 *
 * The state beyond CMA-ES: the generations completed, their history rows and the
 * best-ever candidate. The checkpoint holds it with the CMA-ES state.
 *
 * Checkpoint format (version STANCE_OPT_CKPT_VERSION; integers and IEEE doubles
 * little-endian whatever the host, stance/base/bytes.h):
 *   0..7    magic "stOPTCK\0"
 *   8..11   version (u32)        12..15  dimension (u32, 22)    16..19  lambda (u32)
 *   20..27  settings hash (u64, stance_opt_settings_hash)
 *   28..31  generations G (u32)  32..39  evaluations (u64)
 *   40..    best-ever candidate: x (22 f64), j, j_fail, j_pos, t_fall (f64), stood,
 *           generation (u32)
 *           history: G records of gen (u32), evals (u64), best_j (f64), best_stood (u32),
 *           median_j, sigma (f64), stood (u32), best_ever_j (f64), best_ever_stood (u32)
 *           CMA-ES blob length (u64), the blob (stance_cmaes_save, its own CRC inside)
 *   last 4  CRC-32 (stance_crc32: IEEE, reflected 0xEDB88320) of every byte before it
 * A reader refuses a checkpoint with a bad magic, version, length or CRC, another
 * dimension or lambda, or another settings hash. */
#ifndef STANCE_SEARCH_CHECKPOINT_H
#define STANCE_SEARCH_CHECKPOINT_H

#include <stddef.h>
#include <stdint.h>

#include "stance/search/cmaes.h"
#include "stance/search/optimize.h"

#define STANCE_OPT_CKPT_VERSION 1

/* one generation's summary (a history row) */
typedef struct stance_opt_gen {
    uint32_t gen;
    uint64_t evals;
    double   best_j;
    uint32_t best_stood;
    double   median_j;
    double   sigma;
    uint32_t nstood;
    double   best_ever_j;
    uint32_t best_ever_stood;
} stance_opt_gen;

/* the optimizer's state beyond CMA-ES */
typedef struct stance_opt_state {
    long     ngen;                        /* completed generations                    */
    long     evals;
    stance_opt_gen *hist;                 /* ngen rows (heap; free())                 */
    long     cap;
    double   best_x[STANCE_OPT_DIM];
    double   best_j, best_j_fail, best_j_pos, best_t_fall;
    uint32_t best_stood, best_gen;        /* best_gen 0: none yet                     */
} stance_opt_state;

/* append a history row; 0, or -1 out of memory */
int stance_opt_state_push(stance_opt_state *st, const stance_opt_gen *g);

/* Write st and the CMA-ES state es, for settings of this hash and lambda, to path
 * (atomically, stance/base/file.h). 0, or -1 with a message naming the file. */
int stance_opt_ckpt_write(const char *path, const stance_opt_state *st, uint64_t hash,
                          int lambda, const stance_cmaes *es, char *err, size_t errlen);

/* Load the checkpoint at path into st (its history appended to st->hist) and es (of
 * lambda, the dimension STANCE_OPT_DIM); refused unless made with this hash and
 * lambda. 0, or -1 with a message naming the file. */
int stance_opt_ckpt_read(const char *path, stance_opt_state *st, uint64_t hash, int lambda,
                         stance_cmaes *es, char *err, size_t errlen);

#endif
