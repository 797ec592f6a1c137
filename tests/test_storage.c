/* tests of src/io/storage.c: OpenSim Storage / motion files */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "stance/io/storage.h"

typedef struct {
    char dir[64];
    char path[128];   /* last file written by put() */
} tmpdir;

/* write `text` (n bytes) to DIR/name; remembers the path */
static const char *put(tmpdir *td, const char *name, const char *text, size_t n)
{
    FILE *f;
    snprintf(td->path, sizeof td->path, "%s/%s", td->dir, name);
    f = fopen(td->path, "wb");
    if (!f) { perror(td->path); exit(2); }
    if (fwrite(text, 1, n, f) != n || fclose(f)) { perror(td->path); exit(2); }
    return td->path;
}

static const char *puts_file(tmpdir *td, const char *name, const char *text)
{
    return put(td, name, text, strlen(text));
}

/* reading `text` fails with a message starting "PATH:LINE:" and containing `what` */
static void expect_error(tmpdir *td, const char *name, const char *text, int line,
                         const char *what)
{
    stance_table t;
    char err[512], prefix[200];
    const char *p = puts_file(td, name, text);
    int rc = stance_table_read(p, &t, err, sizeof err);
    snprintf(prefix, sizeof prefix, "%s:%d: ", p, line);
    CHECK_MSG(rc == -1, "%s: expected an error", name);
    CHECK_MSG(!strncmp(err, prefix, strlen(prefix)), "%s: message '%s' should start '%s'",
              name, err, prefix);
    CHECK_MSG(strstr(err, what) != NULL, "%s: message '%s' should mention '%s'", name, err,
              what);
    CHECK(t.label == NULL && t.data == NULL && t.nrow == 0 && t.ncol == 0);
    unlink(p);
}

static void test_round_trip(tmpdir *td)
{
    static const char *const lab[4] = { "time", "hip_flexion_r", "pelvis_ty", "x y" };
    double data[3 * 4] = {
        0.0, 0.1, 0.95, -1.0 / 3.0,
        0.01, 1e-300, -2.5e+17, 3.14159265358979312,
        0.01, -0.0, 123456789.123456789, 4.9e-324,
    };
    stance_table t;
    char err[512];
    FILE *f;
    int r, c, same = 1;
    const char *p = puts_file(td, "rt.sto", "");

    f = fopen(p, "w");
    CHECK(f != NULL);
    if (!f) return;
    CHECK(stance_table_write(f, "round trip", 1, 4, lab, 3, data) == 0);
    CHECK(fclose(f) == 0);
    CHECK_MSG(stance_table_read(p, &t, err, sizeof err) == 0, "%s", err);
    CHECK(!strcmp(t.name, "round trip"));
    CHECK(t.in_degrees == 1);
    CHECK(t.ncol == 4 && t.nrow == 3);
    if (t.ncol == 4 && t.nrow == 3) {
        for (c = 0; c < 4; c++) CHECK_MSG(!strcmp(t.label[c], lab[c]), "label %d", c);
        for (r = 0; r < 3; r++)
            for (c = 0; c < 4; c++)
                if (memcmp(&t.data[r * 4 + c], &data[r * 4 + c], sizeof(double))) same = 0;
        CHECK_MSG(same, "values read back bit for bit (sign of -0 included)");
        CHECK(stance_table_col(&t, "pelvis_ty") == 2);
        CHECK(stance_table_col(&t, "x y") == 3);
        CHECK(stance_table_col(&t, "time") == 0);
        CHECK(stance_table_col(&t, "nope") == -1);
    }
    stance_table_free(&t);
    CHECK(t.label == NULL && t.data == NULL && t.ncol == 0);
    stance_table_free(&t);   /* twice is harmless */

    /* the header is OpenSim's version-1 header, exactly */
    {
        char buf[512];
        size_t n;
        const char *want = "round trip\nversion=1\nnRows=3\nnColumns=4\ninDegrees=yes\n"
                           "endheader\ntime\thip_flexion_r\tpelvis_ty\tx y\n0\t0.1\t0.95\t";
        f = fopen(p, "r");
        CHECK(f != NULL);
        if (f) {
            n = fread(buf, 1, sizeof buf - 1, f);
            buf[n] = '\0';
            fclose(f);
            CHECK_MSG(!strncmp(buf, want, strlen(want)), "header:\n%s", buf);
        }
    }

    /* inDegrees=no is written and read back */
    f = fopen(p, "w");
    CHECK(f != NULL);
    if (f) {
        CHECK(stance_table_write(f, "", 0, 4, lab, 1, data) == 0);
        fclose(f);
        CHECK_MSG(stance_table_read(p, &t, err, sizeof err) == 0, "%s", err);
        CHECK(t.in_degrees == 0 && t.nrow == 1);
        CHECK(t.name[0] != '\0');   /* an empty name is replaced so line 1 is not blank */
        stance_table_free(&t);
    }
    unlink(p);

    /* a full device: the write error is reported */
    f = fopen("/dev/full", "w");
    if (f) {
        CHECK(stance_table_write(f, "x", 0, 4, lab, 3, data) == -1);
        fclose(f);
    }
}

static void test_old_mot(tmpdir *td)
{
    stance_table t;
    char err[512];
    const char *p = puts_file(td, "old.mot",
        "Coordinates\n"
        "version=1\n"
        "nRows=3\n"
        "nColumns=3\n"
        "inDegrees=yes\n"
        "\n"
        "Units are S.I. units (second, meters, Newtons, ...)\n"
        "Angles are in degrees.\n"
        "some text with = signs = here\n"
        "nRows = 99\n"
        "\n"
        "endheader\n"
        "\n"
        "   time   knee_angle_r    pelvis_ty  \n"
        "  0.00   -10.5   0.95\n"
        "\n"
        "  0.01\t-11\t 9.4e-01\n"
        "  0.01   -12    1E0  \n"
        "\n\n");
    CHECK_MSG(stance_table_read(p, &t, err, sizeof err) == 0, "%s", err);
    CHECK(!strcmp(t.name, "Coordinates"));
    CHECK(t.in_degrees == 1);
    CHECK(t.ncol == 3 && t.nrow == 3);
    if (t.ncol == 3 && t.nrow == 3) {
        CHECK(!strcmp(t.label[1], "knee_angle_r") && !strcmp(t.label[2], "pelvis_ty"));
        CHECK(t.data[1] == -10.5 && t.data[5] == 0.94 && t.data[8] == 1.0 && t.data[6] == 0.01);
        CHECK_NEAR(t.data[4], -11.0, 0.0);
        CHECK_REL(t.data[2], 0.95, 1e-15);
    }
    stance_table_free(&t);

    /* inDegrees=no, tab-separated labels with a trailing tab */
    p = puts_file(td, "rad.sto", "name only\ninDegrees=no\nendheader\ntime\ta\tb\t\n1\t2\t3\n");
    CHECK_MSG(stance_table_read(p, &t, err, sizeof err) == 0, "%s", err);
    CHECK(t.in_degrees == 0 && t.ncol == 3 && t.nrow == 1);
    stance_table_free(&t);

    /* no inDegrees line: no */
    p = puts_file(td, "nodeg.sto", "n\nendheader\ntime\n0\n1\n");
    CHECK_MSG(stance_table_read(p, &t, err, sizeof err) == 0, "%s", err);
    CHECK(t.in_degrees == 0 && t.ncol == 1 && t.nrow == 2);
    stance_table_free(&t);
}

static void test_crlf(tmpdir *td)
{
    stance_table t;
    char err[512];
    const char *p = puts_file(td, "crlf.mot",
        "crlf motion\r\nversion=1\r\ninDegrees=yes\r\nendheader\r\n"
        "time\tq1\tq2\r\n0\t1\t2\r\n0.5\t3\t4\r\n\r\n");
    CHECK_MSG(stance_table_read(p, &t, err, sizeof err) == 0, "%s", err);
    CHECK(!strcmp(t.name, "crlf motion"));
    CHECK(t.in_degrees == 1);
    CHECK(t.ncol == 3 && t.nrow == 2);
    if (t.ncol == 3 && t.nrow == 2) {
        CHECK(!strcmp(t.label[2], "q2"));
        CHECK(t.data[5] == 4.0);
    }
    stance_table_free(&t);
    /* an error line number in a CRLF file */
    expect_error(td, "crlf_bad.mot", "n\r\nendheader\r\ntime q\r\n0 1\r\n1 x\r\n", 5,
                 "expected a number");
    /* no final newline */
    p = puts_file(td, "nofinal.sto", "n\nendheader\ntime q\n0 1\n1 2");
    CHECK_MSG(stance_table_read(p, &t, err, sizeof err) == 0, "%s", err);
    CHECK(t.nrow == 2 && t.data[3] == 2.0);
    stance_table_free(&t);
}

static void test_long_lines(tmpdir *td)
{
    enum { NC = 3000, NR = 5 };
    size_t cap = 200000 + (size_t)NC * NR * 40, n = 0;
    char *text = malloc(cap);
    stance_table t;
    char err[512];
    int r, c, ok = 1;
    const char *p;
    CHECK(text != NULL);
    if (!text) return;
    n += (size_t)sprintf(text + n, "long\nDescription: ");
    for (c = 0; c < 100000; c++) text[n++] = (char)('a' + c % 26);   /* 100 kB header line */
    n += (size_t)sprintf(text + n, "\ninDegrees=no\nendheader\ntime");
    for (c = 1; c < NC; c++) n += (size_t)sprintf(text + n, "\tcolumn_with_a_long_name_%d", c);
    text[n++] = '\n';
    for (r = 0; r < NR; r++) {
        n += (size_t)sprintf(text + n, "%d", r);
        for (c = 1; c < NC; c++) n += (size_t)sprintf(text + n, "\t%.17g", r * 1000.0 + c / 7.0);
        text[n++] = '\n';
    }
    p = put(td, "long.sto", text, n);
    free(text);
    CHECK_MSG(stance_table_read(p, &t, err, sizeof err) == 0, "%s", err);
    CHECK(t.ncol == NC && t.nrow == NR);
    if (t.ncol == NC && t.nrow == NR) {
        CHECK(!strcmp(t.label[NC - 1], "column_with_a_long_name_2999"));
        for (r = 0; r < NR; r++)
            for (c = 1; c < NC; c++)
                if (t.data[r * NC + c] != r * 1000.0 + c / 7.0) ok = 0;
        CHECK_MSG(ok, "every value of the wide file read exactly");
        CHECK(stance_table_col(&t, "column_with_a_long_name_1234") == 1234);
    }
    stance_table_free(&t);
    unlink(p);
}

static void test_errors(tmpdir *td)
{
    stance_table t;
    char err[512], missing[160];

    snprintf(missing, sizeof missing, "%s/does_not_exist.mot", td->dir);
    CHECK(stance_table_read(missing, &t, err, sizeof err) == -1);
    CHECK_MSG(!strncmp(err, missing, strlen(missing)) && strstr(err, "cannot read"),
              "missing file: '%s'", err);

    expect_error(td, "empty.mot", "", 1, "empty file");
    expect_error(td, "noend.mot", "name\nversion=1\ninDegrees=yes\ntime q\n0 1\n", 5,
                 "endheader");
    expect_error(td, "nolabels.mot", "name\ninDegrees=no\nendheader\n\n\n", 5,
                 "column labels");
    expect_error(td, "norows.mot", "name\nendheader\ntime a b\n\n", 4, "found none");
    expect_error(td, "norows2.mot", "name\nendheader\ntime a b", 3, "found none");
    expect_error(td, "short.mot", "name\nendheader\ntime a b\n0 1 2\n0.1 1\n", 5,
                 "expected 3 numbers");
    expect_error(td, "long.mot", "name\nendheader\ntime a b\n0 1 2\n0.1 1 2 3 4\n", 5,
                 "got 5");
    expect_error(td, "nonnum.mot", "name\nendheader\ntime a b\n0 1 2\n0.1 1 2x\n", 5,
                 "column 3 (b): expected a number, got '2x'");
    expect_error(td, "nonnum2.mot", "name\nendheader\ntime a b\n0 1 2\n0.1 - 2\n", 5,
                 "expected a number");
    expect_error(td, "nan.mot", "name\nendheader\ntime a b\n0 1 nan\n", 4, "finite");
    expect_error(td, "inf.mot", "name\nendheader\ntime a b\n0 -inf 1\n", 4, "finite");
    expect_error(td, "overflow.mot", "name\nendheader\ntime a b\n0 1e999 1\n", 4, "finite");
    expect_error(td, "time.mot", "name\nendheader\ntime a\n0 1\n0.2 1\n\n0.1 1\n", 7,
                 "time must not decrease");
    expect_error(td, "dup.mot", "name\nx\nendheader\ntime a b a\n0 1 2 3\n", 4,
                 "duplicate column label 'a'");
    expect_error(td, "dup2.mot", "name\nendheader\ntime\ttime\n0 1\n", 3, "duplicate");
    expect_error(td, "deg.mot", "name\ninDegrees=maybe\nendheader\ntime\n0\n", 2,
                 "inDegrees: expected yes or no");

    /* a NULL / zero-length error buffer is tolerated */
    CHECK(stance_table_read(missing, &t, NULL, 0) == -1);
}

int main(void)
{
    tmpdir td;
    memset(&td, 0, sizeof td);
    strcpy(td.dir, "/tmp/stance_test_storage_XXXXXX");
    if (!mkdtemp(td.dir)) { perror("mkdtemp"); return 2; }
    test_round_trip(&td);
    test_old_mot(&td);
    test_crlf(&td);
    test_long_lines(&td);
    test_errors(&td);
    {
        /* remove whatever is left in the directory */
        static const char *const left[] = { "old.mot", "rad.sto", "nodeg.sto", "crlf.mot",
                                            "nofinal.sto", "rt.sto" };
        size_t i;
        char p[160];
        for (i = 0; i < sizeof left / sizeof left[0]; i++) {
            snprintf(p, sizeof p, "%s/%s", td.dir, left[i]);
            unlink(p);
        }
        rmdir(td.dir);
    }
    return check_report("test_storage");
}
