/* stance — the time plots of a recorded run (include/stance/view/run.h): one SVG per
 * quantity (stance_svg_timeplot of include/stance/evaluate/svg.h), every recorded row a
 * point:
 *   com_height.svg      mass center height above the floor (m)
 *   com_sway.svg        mass center sway from its first position, AP (+ forward) and
 *                       ML (+ right) (cm)
 *   joints.svg          the rotational joint coordinates outside the pelvis (deg)
 *   activations.svg     the activations of the six muscles of the paper's Fig 6
 *   floor.svg           floor displacement, AP and ML (cm)
 *   contact_forces.svg  each foot's floor force, x (forward), y (up), z (right) (N)
 *   cop.svg             each foot's centre of pressure, AP and ML (cm) */
#ifndef STANCE_VIEW_PLOT_H
#define STANCE_VIEW_PLOT_H
#include <stddef.h>
#include "stance/view/run.h"
#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_VIEW_NPLOT 7
extern const char *const stance_view_plot_file[STANCE_VIEW_NPLOT];

/* Write every plot of r into the existing folder dir, each file atomically. Returns 0,
 * or -1 with a message in err (the files written before it stay). */
int stance_view_plot(const stance_view_run *r, const char *dir, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
