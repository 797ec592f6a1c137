/* stance — the tables of `stance evaluate`, from the study's measures
 * (include/stance/evaluate/results.h), into its output folder
 * (include/stance/evaluate/outdir.h):
 *   runs.csv             one row per simulation: u_ff, direction, source, ran, stood,
 *                        blowup, t_fall, t_end, J (and the robustness variants)
 *   responses.csv        Eq 13 per u_ff, direction and muscle: baseline, integrated
 *                        activation, radar value
 *   table1.txt/.csv      Table 1 (only with an experiment)
 *   fig6b.txt/.csv       per muscle and u_ff: similarity (with an experiment), direction
 *                        of maximal response, resultant direction and its half-plane,
 *                        beside the published statements
 *   table2.txt/.csv      Table 2: K, B, I, C, relative stiffness per u_ff
 * and as text: which directions stood, Table 1, Fig 6B and Table 2, optionally beside
 * the numbers printed in Kaminishi et al. (2019). */
#ifndef STANCE_EVALUATE_TABLES_H
#define STANCE_EVALUATE_TABLES_H

#include <stdio.h>

#include "stance/evaluate/outdir.h"
#include "stance/evaluate/results.h"

#ifdef __cplusplus
extern "C" {
#endif

/* write the tables above into od (failures set od->bad, said on stderr) */
void stance_eval_write_tables(stance_outdir *od, const stance_eval_results *R);

/* the stance per direction, Table 1 (with an experiment, or with beside_paper), Fig 6B
 * and Table 2 as text on f; beside_paper: with the paper's values */
void stance_eval_print_tables(FILE *f, const stance_eval_results *R, int beside_paper);

#ifdef __cplusplus
}
#endif

#endif
