/* Tests of the data folder (src/base/data.c) against expectations written out by hand:
 * the paths one file names inside another (absolute as written, params/REST in the data
 * folder, anything else beside the naming file), joining, the test of a data folder
 * (a folder holding model/; a missing folder, a file and a folder without model/ each
 * refused with its message), and the search order: the folder given, then STANCE_DATA
 * (an empty one ignored, a bad one an error), a folder given or found that is the
 * working folder's params/ named "params", trailing '/' dropped, and "no data folder"
 * (status 1, "params") in a folder with none. Prints "test_data: N passed, N failed". */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "stance/base/data.h"

#define STR_EQ(a, b) CHECK_MSG(strcmp((a), (b)) == 0, "got \"%s\", expected \"%s\"", (a), (b))

static char root[] = "/tmp/stance_test_data.XXXXXX";

static void mkdir_or_die(const char *p)
{
    if (mkdir(p, 0777) && !stance_data_check(p, NULL, 0)) { perror(p); exit(2); }
}

static void test_resolve(void)
{
    char out[64], err[256];
    CHECK(stance_data_resolve(out, sizeof out, "D", "a/b/setup.txt", "/abs/p.txt", err, sizeof err) == 0);
    STR_EQ(out, "/abs/p.txt");
    CHECK(stance_data_resolve(out, sizeof out, "D", "a/b/setup.txt", "params/posture/x.txt", err, sizeof err) == 0);
    STR_EQ(out, "D/posture/x.txt");
    CHECK(stance_data_resolve(out, sizeof out, "D", "a/b/setup.txt", "../p.txt", err, sizeof err) == 0);
    STR_EQ(out, "a/b/../p.txt");
    CHECK(stance_data_resolve(out, sizeof out, "D", "setup.txt", "p.txt", err, sizeof err) == 0);
    STR_EQ(out, "p.txt");
    CHECK(stance_data_resolve(out, sizeof out, "D", "/setup.txt", "p.txt", err, sizeof err) == 0);
    STR_EQ(out, "/p.txt");
    /* "params" alone or "paramsX/" is not the data folder's */
    CHECK(stance_data_resolve(out, sizeof out, "D", "a/s.txt", "paramsX/p.txt", err, sizeof err) == 0);
    STR_EQ(out, "a/paramsX/p.txt");
    CHECK(stance_data_resolve(out, 8, "D", "a/b/setup.txt", "params/posture/x.txt", err, sizeof err) == -1);
    STR_EQ(err, "a/b/setup.txt: params/posture/x.txt: path too long");
    CHECK(stance_data_join(out, sizeof out, "D", "model/m", err, sizeof err) == 0);
    STR_EQ(out, "D/model/m");
    CHECK(stance_data_join(out, 5, "D", "model/m", err, sizeof err) == -1);
    STR_EQ(err, "D/model/m: path too long");
}

static void test_check_and_find(void)
{
    char p[700], q[800], out[STANCE_DATA_PATH], err[STANCE_DATA_PATH], cwd[1024];
    FILE *f;
    int st;
    snprintf(p, sizeof p, "%s/nosuch", root);
    CHECK(stance_data_check(p, err, sizeof err) == -1);
    snprintf(q, sizeof q, "%s: no such folder", p);
    STR_EQ(err, q);
    snprintf(p, sizeof p, "%s/file", root);
    f = fopen(p, "w");
    if (!f || fclose(f)) { perror(p); exit(2); }
    CHECK(stance_data_check(p, err, sizeof err) == -1);
    snprintf(q, sizeof q, "%s: a file, not a data folder", p);
    STR_EQ(err, q);
    snprintf(p, sizeof p, "%s/params", root);
    mkdir_or_die(p);
    CHECK(stance_data_check(p, err, sizeof err) == -1);
    CHECK_MSG(strstr(err, "params: not a data folder (no model/ in it") != NULL, "%s", err);
    snprintf(p, sizeof p, "%s/params/model", root);
    mkdir_or_die(p);
    snprintf(p, sizeof p, "%s/params", root);
    CHECK(stance_data_check(p, err, sizeof err) == 0);

    /* the folder given, as spelled; STANCE_DATA below it */
    unsetenv(STANCE_DATA_ENV);
    snprintf(q, sizeof q, "%s/params///", root);
    CHECK(stance_data_find(q, NULL, out, sizeof out, err, sizeof err) == 0);
    STR_EQ(out, p);
    setenv(STANCE_DATA_ENV, root, 1);
    CHECK(stance_data_find(p, NULL, out, sizeof out, err, sizeof err) == 0);
    STR_EQ(out, p);
    CHECK(stance_data_find(NULL, NULL, out, sizeof out, err, sizeof err) == -1);
    CHECK_MSG(strstr(err, "not a data folder") != NULL, "%s", err);
    setenv(STANCE_DATA_ENV, p, 1);
    CHECK(stance_data_find(NULL, NULL, out, sizeof out, err, sizeof err) == 0);
    STR_EQ(out, p);
    snprintf(q, sizeof q, "%s/nosuch", root);
    CHECK(stance_data_find(q, NULL, out, sizeof out, err, sizeof err) == -1);

    /* in ROOT: the working folder's params/ is named "params", whoever names it */
    if (!getcwd(cwd, sizeof cwd) || chdir(root)) { perror(root); exit(2); }
    CHECK(stance_data_find(p, NULL, out, sizeof out, err, sizeof err) == 0);
    STR_EQ(out, "params");
    CHECK(stance_data_find(NULL, NULL, out, sizeof out, err, sizeof err) == 0);
    STR_EQ(out, "params");
    setenv(STANCE_DATA_ENV, "", 1);          /* empty: ignored */
    st = stance_data_find(NULL, NULL, out, sizeof out, err, sizeof err);
    /* this test program's folder has no ../params or ../share/stance data unless it
     * runs in the tree (build/rel/ -> build/params: none): then ./params is found */
    CHECK(st == 0);
    STR_EQ(out, "params");
    /* a folder with no data folder in it, and none beside this program (build/rel/) */
    snprintf(p, sizeof p, "%s/params/model", root);
    if (chdir(p)) { perror(p); exit(2); }
    st = stance_data_find(NULL, "/nonexistent/bin/prog", out, sizeof out, err, sizeof err);
    CHECK(st == 1);
    STR_EQ(out, "params");
    CHECK_MSG(strstr(err, "no data folder found") != NULL, "%s", err);
    unsetenv(STANCE_DATA_ENV);
    if (chdir(cwd)) { perror(cwd); exit(2); }
}

int main(void)
{
    char cmd[700];
    if (!mkdtemp(root)) { perror(root); return 2; }
    test_resolve();
    test_check_and_find();
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", root);
    if (system(cmd) != 0) fprintf(stderr, "test_data: could not remove %s\n", root);
    return check_report("test_data");
}
