/* stance — the version of this source tree: MAJOR.MINOR.PATCH, and
 * STANCE_VERSION_NUMBER = 10000 MAJOR + 100 MINOR + PATCH for comparisons. */
#ifndef STANCE_BASE_VERSION_H
#define STANCE_BASE_VERSION_H

#define STANCE_VERSION_MAJOR  0
#define STANCE_VERSION_MINOR  9
#define STANCE_VERSION_PATCH  0
#define STANCE_VERSION        "0.9.0"
#define STANCE_VERSION_NUMBER (10000 * STANCE_VERSION_MAJOR + 100 * STANCE_VERSION_MINOR \
                               + STANCE_VERSION_PATCH)

#endif
