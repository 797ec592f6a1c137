/* Tests of the study setup file reader (src/sim/setup.c) against expectations written out by
 * hand: every key read with its line, comments and blank lines skipped, a missing file
 * (1, nothing set), and each refusal with its PATH:LINE message: an unknown key, a key
 * given twice (naming the first line), no path or two paths, a path too long. After a
 * refusal no key is reported present. Applying a setup to a command's options: a key
 * fills only an option not given, a given option that differs wins with a note naming
 * both, an absent key leaves the option alone; --setup of a missing file is an error;
 * its paths are resolved (params/REST in the data folder, absolute as written, others
 * beside the setup file), and one too long once resolved is refused.
 * Prints "test_setup: N passed, N failed". */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "stance/integrate/integrator.h"
#include "stance/sim/setup.h"

static char root[] = "/tmp/stance_test_setup.XXXXXX";
static char path[600];   /* ROOT/setup.txt */

#define STR_EQ(a, b) CHECK_MSG(strcmp((a), (b)) == 0, "got \"%s\", expected \"%s\"", (a), (b))

/* write text as the setup file and read it */
static int read_text(const char *text, stance_setup *s, char *err, size_t errlen)
{
    FILE *f = fopen(path, "wb");
    if (!f || fputs(text, f) == EOF || fclose(f)) { perror(path); exit(2); }
    err[0] = 0;
    return stance_setup_read(path, s, err, errlen);
}

/* err is "ROOT/setup.txt:LINE: " followed by msg */
static void check_error(const char *err, int line, const char *msg)
{
    char want[1200];
    snprintf(want, sizeof want, "%s:%d: %s", path, line, msg);
    STR_EQ(err, want);
}

static void test_good_file(void)
{
    stance_setup s;
    char err[1024];
    int st = read_text("# the world of a study\n\nposture params/posture/knee_locked.txt\n"
                       "limits  params/limits/demers2017.txt   # the stops\n"
                       "model params/model/gait2392_70\ncontact\tparams/contact\n", &s, err,
                       sizeof err);
    CHECK(st == 0);
    CHECK(s.has[STANCE_SETUP_MODEL] && s.has[STANCE_SETUP_LIMITS]);
    CHECK(s.has[STANCE_SETUP_CONTACT] && s.has[STANCE_SETUP_POSTURE]);
    STR_EQ(s.path[STANCE_SETUP_POSTURE], "params/posture/knee_locked.txt");
    STR_EQ(s.path[STANCE_SETUP_LIMITS], "params/limits/demers2017.txt");
    STR_EQ(s.path[STANCE_SETUP_MODEL], "params/model/gait2392_70");
    STR_EQ(s.path[STANCE_SETUP_CONTACT], "params/contact");
    CHECK(s.line[STANCE_SETUP_POSTURE] == 3 && s.line[STANCE_SETUP_LIMITS] == 4);
    CHECK(s.line[STANCE_SETUP_MODEL] == 5 && s.line[STANCE_SETUP_CONTACT] == 6);
    STR_EQ(stance_setup_key(STANCE_SETUP_LIMITS), "limits");
    STR_EQ(stance_setup_key(STANCE_SETUP_NKEY), "?");

    st = read_text("posture p.txt\n", &s, err, sizeof err);      /* the others stay absent */
    CHECK(st == 0 && s.has[STANCE_SETUP_POSTURE]);
    CHECK(!s.has[STANCE_SETUP_MODEL] && !s.has[STANCE_SETUP_LIMITS] && !s.has[STANCE_SETUP_CONTACT]);
    st = read_text("# nothing\n", &s, err, sizeof err);
    CHECK(st == 0 && !s.has[0] && !s.has[1] && !s.has[2] && !s.has[3]);
}

static void test_missing_file(void)
{
    stance_setup s;
    char err[1024], p[700];
    int st;
    err[0] = 0;
    snprintf(p, sizeof p, "%s/none.txt", root);
    st = stance_setup_read(p, &s, err, sizeof err);
    CHECK(st == 1 && err[0] == 0);
    CHECK(!s.has[0] && !s.has[1] && !s.has[2] && !s.has[3]);
}

static void test_refusals(void)
{
    stance_setup s;
    char err[1024], text[STANCE_SETUP_PATH + 64];
    int st;
    st = read_text("model m\nposterior p\n", &s, err, sizeof err);
    CHECK(st == -1);
    check_error(err, 2, "unknown key 'posterior': expected model, limits, contact, posture, "
                "method, rtol or atol");
    CHECK(!s.has[STANCE_SETUP_MODEL]);

    st = read_text("posture a.txt\n# again\nposture b.txt\n", &s, err, sizeof err);
    CHECK(st == -1);
    check_error(err, 3, "posture given twice (first on line 1)");
    CHECK(!s.has[STANCE_SETUP_POSTURE]);

    st = read_text("limits\n", &s, err, sizeof err);
    CHECK(st == -1);
    check_error(err, 1, "limits: expected one path (limits PATH), got 0 fields");
    st = read_text("contact a b\n", &s, err, sizeof err);
    CHECK(st == -1);
    check_error(err, 1, "contact: expected one path (contact PATH), got 2 fields");

    strcpy(text, "model ");
    memset(text + 6, 'x', STANCE_SETUP_PATH);
    strcpy(text + 6 + STANCE_SETUP_PATH, "\n");
    st = read_text(text, &s, err, sizeof err);
    CHECK(st == -1);
    CHECK_MSG(strstr(err, "setup.txt:1: model: path longer than 1023 characters") != NULL,
              "got \"%s\"", err);
    memset(text + 6, 'y', STANCE_SETUP_PATH - 1);           /* the longest that fits */
    strcpy(text + 6 + STANCE_SETUP_PATH - 1, "\n");
    st = read_text(text, &s, err, sizeof err);
    CHECK(st == 0 && strlen(s.path[STANCE_SETUP_MODEL]) == STANCE_SETUP_PATH - 1);
}

/* the notes stance_setup_apply wrote to a temporary file */
static void read_notes(FILE *f, char *buf, size_t len)
{
    size_t n;
    rewind(f);
    n = fread(buf, 1, len - 1, f);
    buf[n] = '\0';
}

static void test_apply(void)
{
    stance_setup s;
    char err[1024], notes[2048];
    const char *model = "m0", *limits = NULL, *contact = "c0", *posture = "given.txt";
    const char **slot[STANCE_SETUP_NKEY];
    int given[STANCE_SETUP_NKEY] = { 0, 0, 0, 1 };   /* --posture given */
    FILE *f = tmpfile();
    slot[STANCE_SETUP_MODEL] = &model;
    slot[STANCE_SETUP_LIMITS] = &limits;
    slot[STANCE_SETUP_CONTACT] = &contact;
    slot[STANCE_SETUP_POSTURE] = &posture;
    if (!f) { CHECK(!"tmpfile"); return; }
    CHECK(read_text("limits l.txt\nposture p.txt\nmodel m1\n", &s, err, sizeof err) == 0);
    stance_setup_apply(&s, slot, given, "S", "who", f);
    STR_EQ(model, "m1");            /* not given: the setup's */
    STR_EQ(limits, "l.txt");        /* not given, NULL before */
    STR_EQ(contact, "c0");          /* absent key: untouched */
    STR_EQ(posture, "given.txt");   /* given: wins */
    read_notes(f, notes, sizeof notes);
    STR_EQ(notes, "who: note: --posture given.txt replaces p.txt of S\n");
    fclose(f);
    /* a given option equal to the setup's: no note; no stream: no note either */
    f = tmpfile();
    if (!f) { CHECK(!"tmpfile"); return; }
    posture = "p.txt";
    stance_setup_apply(&s, slot, given, "S", "who", f);
    read_notes(f, notes, sizeof notes);
    STR_EQ(notes, "");
    fclose(f);
    posture = "other.txt";
    stance_setup_apply(&s, slot, given, "S", "who", NULL);
    STR_EQ(posture, "other.txt");
    /* --setup FILE: a missing file and a bad line are refused (-1), a good one applied */
    {
        char missing[700];
        const char *lim2 = NULL;
        const char **slot2[STANCE_SETUP_NKEY];
        int none[STANCE_SETUP_NKEY] = { 0, 0, 0, 0 };
        const char *mm = "m", *cc = "c", *pp = "p";
        slot2[STANCE_SETUP_MODEL] = &mm;
        slot2[STANCE_SETUP_LIMITS] = &lim2;
        slot2[STANCE_SETUP_CONTACT] = &cc;
        slot2[STANCE_SETUP_POSTURE] = &pp;
        snprintf(missing, sizeof missing, "%s/none.txt", root);
        CHECK(stance_setup_option(missing, "params", &s, slot2, none, "who", NULL) == -1);
        CHECK(lim2 == NULL);
        CHECK(read_text("limits\n", &s, err, sizeof err) == -1);
        CHECK(stance_setup_option(path, "params", &s, slot2, none, "who", NULL) == -1);
        CHECK(lim2 == NULL);
        CHECK(read_text("limits x.txt\n", &s, err, sizeof err) == 0);
        CHECK(stance_setup_option(path, "params", &s, slot2, none, "who", NULL) == 0);
        snprintf(missing, sizeof missing, "%s/x.txt", root);    /* beside the setup file */
        STR_EQ(lim2 ? lim2 : "(null)", missing);
        STR_EQ(pp, "p");
        /* params/REST: in the data folder; an absolute path as written */
        CHECK(read_text("limits params/limits/l.txt\nposture /abs/p.txt\n", &s, err, sizeof err) == 0);
        CHECK(stance_setup_option(path, "/data", &s, slot2, none, "who", NULL) == 0);
        STR_EQ(lim2 ? lim2 : "(null)", "/data/limits/l.txt");
        STR_EQ(pp, "/abs/p.txt");
        /* a path that fits the file but not once resolved */
        {
            char line[STANCE_SETUP_PATH + 16], want[800];
            memset(line, 0, sizeof line);
            memcpy(line, "model ", 6);
            memset(line + 6, 'm', STANCE_SETUP_PATH - 2);
            line[6 + STANCE_SETUP_PATH - 2] = '\n';
            CHECK(read_text(line, &s, err, sizeof err) == 0);
            CHECK(stance_setup_resolve(&s, path, "params", err, sizeof err) == -1);
            snprintf(want, sizeof want, "%s:1: model: path longer than %d characters once resolved",
                     path, STANCE_SETUP_PATH - 1);
            STR_EQ(err, want);
        }
    }
}

/* method, rtol, atol: read, refused with PATH:LINE, applied where the command line left
 * them alone, with a note where it did not */
static void test_integration(void)
{
    stance_setup s;
    char err[1024], notes[512];
    int method, st;
    double rtol, atol;
    FILE *f;
    st = read_text("posture p.txt\nmethod ros34pw2\nrtol 1e-3\n# no atol\n", &s, err, sizeof err);
    CHECK(st == 0 && s.has_method && s.has_rtol && !s.has_atol);
    CHECK(s.method == STANCE_INT_ROS3 && s.rtol == 1e-3 && s.line_method == 2 && s.line_rtol == 3);
    method = STANCE_INT_DOPRI5;
    rtol = 1e-4;
    atol = 1e-5;
    stance_setup_integration(&s, &method, &rtol, &atol, 0, 0, 0, path, "who", NULL);
    CHECK(method == STANCE_INT_ROS3 && rtol == 1e-3 && atol == 1e-5);
    /* given on the command line: kept, with a note naming both */
    f = tmpfile();
    if (!f) { CHECK(!"tmpfile"); return; }
    method = STANCE_INT_DOPRI5;
    rtol = 2e-4;
    stance_setup_integration(&s, &method, &rtol, &atol, 1, 1, 0, path, "who", f);
    CHECK(method == STANCE_INT_DOPRI5 && rtol == 2e-4);
    read_notes(f, notes, sizeof notes);
    fclose(f);
    CHECK_MSG(strstr(notes, "who: note: --method dopri5 replaces ros34pw2 of ") != NULL
              && strstr(notes, "who: note: --rtol 0.0002 replaces 0.001 of ") != NULL,
              "notes: %s", notes);

    st = read_text("method rk4\n", &s, err, sizeof err);
    CHECK(st == -1 && !s.has_method);
    check_error(err, 1, "method: expected dopri5, ros34pw2 or merson, got 'rk4'");
    st = read_text("atol 1e-5\nrtol 0\n", &s, err, sizeof err);
    CHECK(st == -1 && !s.has_atol);
    check_error(err, 2, "rtol: expected a number in (0, 1), got '0'");
    st = read_text("rtol x\n", &s, err, sizeof err);
    CHECK(st == -1);
    check_error(err, 1, "rtol: expected a number in (0, 1), got 'x'");
    st = read_text("method dopri5\nmethod dopri5\n", &s, err, sizeof err);
    CHECK(st == -1);
    check_error(err, 2, "method given twice (first on line 1)");
    st = read_text("atol 1e-5 1e-6\n", &s, err, sizeof err);
    CHECK(st == -1);
    check_error(err, 1, "atol: expected one value, got 2 fields");
}

int main(void)
{
    if (!mkdtemp(root)) { perror("mkdtemp"); return 2; }
    snprintf(path, sizeof path, "%s/setup.txt", root);
    test_good_file();
    test_missing_file();
    test_refusals();
    test_apply();
    test_integration();
    unlink(path);
    CHECK_MSG(rmdir(root) == 0, "%s: not empty after the tests", root);
    return check_report("test_setup");
}
