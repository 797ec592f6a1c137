/* stance — the whole public API in one include, for programs that embed the engine:
 *
 *     #include "stance/stance.h"      (compile with -Iinclude, link the library objects)
 *
 * The headers below are listed bottom up, in the layers of src/ (src/README.md): each
 * includes only its own layer and the layers before it. Every header also works alone
 * and from C++ (extern "C"). The version macros (STANCE_VERSION...) are in
 * stance/base/version.h. */
#ifndef STANCE_STANCE_H
#define STANCE_STANCE_H

/* base */
#include "stance/base/bytes.h"
#include "stance/base/clock.h"
#include "stance/base/consts.h"
#include "stance/base/data.h"
#include "stance/base/error.h"
#include "stance/base/file.h"
#include "stance/base/parse.h"
#include "stance/base/pool.h"
#include "stance/base/rng.h"
#include "stance/base/version.h"

/* math */
#include "stance/math/expr.h"
#include "stance/math/linalg.h"
#include "stance/math/spatial.h"
#include "stance/math/nspline.h"
#include "stance/math/spline.h"

/* io */
#include "stance/io/storage.h"
#include "stance/io/textline.h"

/* integrate */
#include "stance/integrate/integrator.h"

/* model */
#include "stance/model/function.h"
#include "stance/model/limit.h"
#include "stance/model/model.h"

/* dynamics */
#include "stance/dynamics/bushing.h"
#include "stance/dynamics/dynamics.h"

/* muscle */
#include "stance/muscle/muscle.h"
#include "stance/muscle/path.h"
#include "stance/muscle/wrap.h"

/* contact */
#include "stance/contact/mesh.h"
#include "stance/contact/contact.h"

/* control */
#include "stance/control/controller.h"
#include "stance/control/delay.h"

/* sim */
#include "stance/sim/objective.h"
#include "stance/sim/perturb.h"
#include "stance/sim/posture.h"
#include "stance/sim/setup.h"
#include "stance/sim/sim.h"
#include "stance/sim/stiff.h"
#include "stance/sim/trial.h"
#include "stance/sim/world.h"

/* analysis */
#include "stance/analysis/balance.h"
#include "stance/analysis/stability.h"

/* search */
#include "stance/search/batch.h"
#include "stance/search/cmaes.h"
#include "stance/search/optimize.h"
#include "stance/search/uff_stage.h"

/* evaluate */
#include "stance/evaluate/evaluate.h"
#include "stance/evaluate/experiment.h"
#include "stance/evaluate/figures.h"
#include "stance/evaluate/outdir.h"
#include "stance/evaluate/results.h"
#include "stance/evaluate/study.h"
#include "stance/evaluate/study_runs.h"
#include "stance/evaluate/svg.h"
#include "stance/evaluate/tables.h"
#include "stance/view/run.h"
#include "stance/view/animate.h"
#include "stance/view/plot.h"

/* import */
#include "stance/import/osim.h"
#include "stance/import/osim_export.h"

#endif
