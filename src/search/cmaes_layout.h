/* stance — private to the CMA-ES (src/search/cmaes.c, src/search/cmaes_state.c): the
 * memory layout that the update and the checkpoints share. */
#ifndef STANCE_SEARCH_CMAES_LAYOUT_H
#define STANCE_SEARCH_CMAES_LAYOUT_H

#include "stance/search/cmaes.h"

/* length of the history of best values (TolFun's window): 10 + ceil(30 n / lambda) */
int  stance_cmaes_history_length(int n, int lambda);

/* point es's arrays into the block after the struct (n and lambda set) */
void stance_cmaes_layout(stance_cmaes *es);

#endif
