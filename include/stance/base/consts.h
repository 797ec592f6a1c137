/* stance — constants used across layers. */
#ifndef STANCE_BASE_CONSTS_H
#define STANCE_BASE_CONSTS_H

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_PI  3.14159265358979323846
#define STANCE_DEG (STANCE_PI / 180.0)         /* radians per degree */

#ifdef __cplusplus
}
#endif

#endif
