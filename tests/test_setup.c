/* Tests of the study setup file reader (src/setup.c) against expectations written out by
 * hand: every key read with its line, comments and blank lines skipped, a missing file
 * (1, nothing set), and each refusal with its PATH:LINE message: an unknown key, a key
 * given twice (naming the first line), no path or two paths, a path too long. After a
 * refusal no key is reported present.
 * Prints "test_setup: N passed, N failed". */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "stance/setup.h"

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
    check_error(err, 2, "unknown key 'posterior': expected model, limits, contact or posture");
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

int main(void)
{
    if (!mkdtemp(root)) { perror("mkdtemp"); return 2; }
    snprintf(path, sizeof path, "%s/setup.txt", root);
    test_good_file();
    test_missing_file();
    test_refusals();
    unlink(path);
    CHECK_MSG(rmdir(root) == 0, "%s: not empty after the tests", root);
    return check_report("test_setup");
}
