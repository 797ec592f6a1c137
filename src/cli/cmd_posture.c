/* stance posture — find the initial quiet-standing posture and write it as a posture
 * file (src/sim/posture.c describes the search). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/consts.h"
#include "cli/cmd.h"
#include "cli/options.h"
#include "stance/sim/posture.h"


static void usage(FILE *f)
{
    const stance_cli_data *D = stance_cli_data_get();
    fprintf(f,
        "usage: stance posture [--model DIR] [--contact DIR] [--hip STANCE_DEG] [--knee STANCE_DEG]\n"
        "                      [--lumbar STANCE_DEG] [--com-ahead M] [-o FILE]\n\n"
        "Finds a quiet-standing posture: the chosen hip flexion, knee angle and lumbar\n"
        "extension (both sides); pelvis tilt, ankle and subtalar angles such that both feet\n"
        "are flat and the mass center is COM-AHEAD metres in front of the ankles; then the\n"
        "pelvis height and a rocking of the whole body by a fraction of a degree such that\n"
        "the feet carry the weight at rest with the centre of pressure under the mass\n"
        "center. Writes the posture file (default: stdout) and a report on stderr.\n"
        "Defaults: --model %s --contact %s --hip 0\n"
        "--knee 0 --lumbar 0 --com-ahead 0.04\n\n"
        "Examples:\n"
        "  stance posture -o quiet.txt\n"
        "  stance posture --knee -5 -o knee_limit.txt\n\n"
        "exit status: 0 success, 1 bad input or no posture found, 2 usage error\n",
        D->model, D->contact);
}

int stance_cmd_posture(int argc, char **argv)
{
    const char *model = stance_cli_data_get()->model, *contact = stance_cli_data_get()->contact;
    const char *out = NULL;
    stance_posture_spec spec;
    stance_posture_report rep;
    char err[STANCE_ERR_MAX], line[8][200];
    const char *comment[8];
    stance_model *m = NULL;
    stance_contact *c = NULL;
    double q[STANCE_MAX_COORD];
    int i, status = STANCE_EXIT_INPUT;
    stance_posture_spec_default(&spec);
    spec.hip_flexion = 0.0;
    spec.knee_angle = 0.0;
    spec.com_ahead = 0.04;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        double *target = NULL, scale = 1.0;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return STANCE_EXIT_OK;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "stance posture: %s needs a value\n", a);
            usage(stderr);
            return STANCE_EXIT_USAGE;
        }
        if (!strcmp(a, "--model")) { model = argv[++i]; continue; }
        if (!strcmp(a, "--contact")) { contact = argv[++i]; continue; }
        if (!strcmp(a, "-o")) { out = argv[++i]; continue; }
        if (!strcmp(a, "--hip")) { target = &spec.hip_flexion; scale = STANCE_DEG; }
        else if (!strcmp(a, "--knee")) { target = &spec.knee_angle; scale = STANCE_DEG; }
        else if (!strcmp(a, "--lumbar")) { target = &spec.lumbar_extension; scale = STANCE_DEG; }
        else if (!strcmp(a, "--com-ahead")) { target = &spec.com_ahead; }
        if (!target) {
            fprintf(stderr, "stance posture: unknown option '%s'\n", a);
            usage(stderr);
            return STANCE_EXIT_USAGE;
        }
        {
            double v;
            /* any number but NaN, infinite and out-of-range ones too */
            if (stance_cli_number("stance posture", a, argv[++i], STANCE_CLI_INF | STANCE_CLI_RANGE, &v))
                return STANCE_EXIT_USAGE;
            *target = v * scale;
        }
    }
    m = stance_model_load(model, err, sizeof err);
    if (!m) { fprintf(stderr, "stance posture: %s\n", err); return STANCE_EXIT_INPUT; }
    c = stance_contact_load(contact, err, sizeof err);
    if (!c) { fprintf(stderr, "stance posture: %s\n", err); goto done; }
    if (stance_posture_find(m, c, &spec, q, &rep, err, sizeof err)) {
        fprintf(stderr, "stance posture: %s\n", err);
        goto done;
    }
    if (snprintf(line[0], sizeof line[0], "source: stance posture --hip %.6g --knee %.6g --lumbar %.6g --com-ahead %.6g (model %s, contact %s)",
                 spec.hip_flexion / STANCE_DEG, spec.knee_angle / STANCE_DEG, spec.lumbar_extension / STANCE_DEG, spec.com_ahead, model, contact)
        >= (int)sizeof line[0])
        line[0][sizeof line[0] - 1] = '\0';    /* long paths: the comment is cut short */
    snprintf(line[1], sizeof line[1], "mass %.4f kg, mass center %.4f m above the floor, %.4f m in front of the ankles",
             rep.mass, rep.com_height, rep.com[0] - rep.ankle_mid[0]);
    snprintf(line[2], sizeof line[2], "floor force at rest %.4f N for a weight of %.4f N, centre of pressure x %.5f m (mass center %.5f m)",
             rep.contact_force, rep.weight, rep.cop_x, rep.com[0]);
    snprintf(line[3], sizeof line[3], "feet pitched %.3f deg (toes up); %d faces in contact, spanning x %.4f .. %.4f m",
             rep.foot_pitch / STANCE_DEG, rep.faces_in_contact, rep.support_x[0], rep.support_x[1]);
    for (i = 0; i < 4; i++) comment[i] = line[i];
    for (i = 0; i < 4; i++) fprintf(stderr, "stance posture: %s\n", line[i]);
    if (out) {
        if (stance_posture_write(out, m, q, spec.floor_y, comment, 4, err, sizeof err)) {
            fprintf(stderr, "stance posture: %s\n", err);
            goto done;
        }
    } else {
        int k;
        for (i = 0; i < 4; i++) printf("# %s\n", comment[i]);
        printf("floor_height %.17g\n", spec.floor_y);
        for (k = 0; k < m->nq; k++) printf("coordinate %-20s %.17g\n", m->coord_name[m->dof_coord[k]], q[k]);
        if (fflush(stdout)) { fprintf(stderr, "stance posture: writing to stdout failed\n"); goto done; }
    }
    status = STANCE_EXIT_OK;
done:
    stance_contact_free(c);
    stance_model_free(m);
    return status;
}
