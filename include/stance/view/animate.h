/* stance — the animation of a recorded run (include/stance/view/run.h): one standalone
 * SVG 1.1 document that plays in a browser with no script (SMIL: each frame is a group
 * whose visibility a discrete <animate> turns on for its 1/fps of a loop as long as the
 * run, repeated).
 *
 * Two views side by side at one scale, y up: sagittal (seen from the right: forward,
 * +X, to the right) and frontal (seen from behind: the body's right, +Z, to the right).
 * Each frame (g.frame, one per 1/fps from the first row to the last, the last row's
 * time included) draws in each view:
 *   rect.floor       the moving floor (the platform, displaced as platform.sto says)
 *   path.skeleton    the segments: each body's joint centre to its children's (a body
 *                    without children: to twice its mass center's offset)
 *   polygon.foot     each contact mesh's outline (the convex hull of its vertices)
 *   path.muscles     the muscle paths, one path per activation tenth (colour: grey at
 *                    0 to red at 1)
 *   circle.com, circle.com-ground, path.com-line   the mass center, its projection on
 *                    the floor and the plumb line between them
 *   path.force       each foot's floor force from its centre of pressure (0.4 m per
 *                    1000 N), only while the foot carries load
 * and once: text.time. Every coordinate lies inside the viewBox (the bounds are those
 * of all frames together). Numbers are printed with '.' (C locale). */
#ifndef STANCE_VIEW_ANIMATE_H
#define STANCE_VIEW_ANIMATE_H
#include <stdio.h>
#include <stddef.h>
#include "stance/view/run.h"
#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_VIEW_FPS        25.0     /* frames per second of `stance animate`        */
#define STANCE_VIEW_FPS_MAX   100.0
#define STANCE_VIEW_FORCE_M   4e-4      /* m of arrow per N of floor force              */

/* the number of frames of run r at fps frames a second */
int stance_view_frame_count(const stance_view_run *r, double fps);

/* Write the animation of r at fps (0 < fps <= STANCE_VIEW_FPS_MAX) to f. Returns 0, or
 * -1 with a message in err (a write failed, out of memory, bad fps). */
int stance_view_animate(FILE *f, const stance_view_run *r, double fps, char *err,
                        size_t errlen);

/* The run folder dir read (stance_view_run_load) and its animation written to path
 * atomically (include/stance/base/file.h); *nframes (may be NULL) gets the frame count.
 * Returns 0, or -1 with a message in err. */
int stance_view_animate_file(const char *dir, const char *path, double fps, int *nframes,
                             char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
