/* stance — mirroring right and left: the mirror muscle, the mirror direction of a
 * perturbation and the mirror image of a controller
 * (include/stance/control/controller.h). */
#include <math.h>
#include <string.h>

#include "stance/control/controller.h"

int stance_mtu_mirror(const stance_model *m, int i)
{
    char buf[STANCE_NAME_MAX];
    size_t n;
    if (i < 0 || i >= m->nmtu) return -1;
    n = strlen(m->mtu_name[i]);
    if (n < 2 || m->mtu_name[i][n - 2] != '_') return -1;
    memcpy(buf, m->mtu_name[i], n + 1);
    if (buf[n - 1] == 'r') buf[n - 1] = 'l';
    else if (buf[n - 1] == 'l') buf[n - 1] = 'r';
    else return -1;
    return stance_mtu_index(m, buf);
}

double stance_mirror_direction(double deg)
{
    double d = fmod(180.0 - deg, 360.0);
    if (d < 0) d += 360.0;
    if (d >= 360.0) d -= 360.0;
    return d;
}

void stance_controller_mirror(const stance_model *m, const stance_controller *c,
                              stance_controller *out)
{
    int i;
    stance_controller src = *c;        /* out may be c */
    *out = src;
    for (i = 0; i < src.nmtu; i++) {
        int j = stance_mtu_mirror(m, i);
        if (j < 0) j = i;
        out->uff[i] = src.uff[j];
        out->group[i] = src.group[j];
    }
}
