/* stance — the figures of `stance evaluate`, from the study's measures
 * (include/stance/evaluate/results.h), drawn by include/stance/evaluate/svg.h into its
 * output folder (include/stance/evaluate/outdir.h) and each parsed back by our XML
 * reader:
 *   fig3b.svg            the translation of Eq 6 with the 70-270 ms window
 *   fig5.svg, fig5.csv   PD gains / mean of the 22, mean and s.d. over u_ff, 270..90
 *                        (the data file beside its picture, from the same legend)
 *   stance.svg           which directions stood, per u_ff (with the robustness marks)
 *   fig6a.svg            radar charts of the six left muscles per u_ff */
#ifndef STANCE_EVALUATE_FIGURES_H
#define STANCE_EVALUATE_FIGURES_H

#include "stance/evaluate/outdir.h"
#include "stance/evaluate/results.h"

#ifdef __cplusplus
extern "C" {
#endif

/* write the figures above into od, in that order (failures set od->bad, said on
 * stderr) */
void stance_eval_write_figures(stance_outdir *od, const stance_eval_results *R);

#ifdef __cplusplus
}
#endif

#endif
