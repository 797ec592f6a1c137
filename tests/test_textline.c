/* Tests of the tokenizing reader of the plain-text parameter files (src/io/textline.c)
 * against expectations written out by hand: the tokens of a line, '#' comments, blank
 * and comment-only lines skipped, line numbers (also at end of file), a NUL byte in a
 * line, a last line without a newline, CRLF line ends, more tokens than a line keeps,
 * the numbers accepted and refused with each wording of the message, the FILE:LINE
 * prefix (line clamped to 1, message cut to the buffer), opening a missing file with and
 * without STANCE_TL_OPTIONAL, and the raw lines of stance_textline_read_line.
 * Prints "test_textline: N passed, N failed". */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "stance/io/textline.h"

static char root[] = "/tmp/stance_test_textline.XXXXXX";
static char path[600];   /* the one test file, ROOT/t.txt */

#define BOTH (STANCE_TL_FINITE_WORD | STANCE_TL_NONFINITE_NOTE)   /* contact's wording */
#define STR_EQ(a, b) CHECK_MSG(strcmp((a), (b)) == 0, "got \"%s\", expected \"%s\"", (a), (b))

/* write n bytes to the test file and open it */
static int open_n(stance_textline_reader *r, const char *text, size_t n, int maxtok, unsigned flags,
                  char *err, size_t errlen)
{
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(text, 1, n, f) != n || fclose(f)) { perror(path); exit(2); }
    return stance_textline_open(r, path, maxtok, flags, err, errlen);
}

static int open_text(stance_textline_reader *r, const char *text, int maxtok, unsigned flags,
                     char *err, size_t errlen)
{
    return open_n(r, text, strlen(text), maxtok, flags, err, errlen);
}

/* "ROOT/t.txt:LINE: msg" */
static const char *at(int line, const char *msg)
{
    static char buf[1024];
    snprintf(buf, sizeof buf, "%s:%d: %s", path, line, msg);
    return buf;
}

/* the next line has exactly the n tokens of want, at line number line */
static void expect_line(stance_textline_reader *r, int line, int n, const char *const *want)
{
    int i, k = stance_textline_next(r);
    CHECK_MSG(k == 1, "stance_textline_next = %d at line %d", k, line);
    if (k != 1) return;
    CHECK_MSG(r->line == line, "line %d, expected %d", r->line, line);
    CHECK_MSG(r->ntok == n, "%d tokens, expected %d", r->ntok, n);
    for (i = 0; i < n && i < r->ntok && i < r->maxtok; i++) STR_EQ(r->tok[i], want[i]);
}

static void test_tokens_comments_blank_lines(void)
{
    static const char *const l4[] = { "alpha", "beta", "gamma" };
    static const char *const l5[] = { "key", "1", "2" };
    static const char *const l7[] = { "indented", "tabbed", "x" };
    static const char *const l8[] = { "last" };
    char err[256] = "";
    stance_textline_reader r;
    CHECK(open_text(&r, "# a comment line\n"
                        "\n"
                        "   \t \v\f \n"
                        "alpha beta  gamma\n"
                        "key 1 2 # a trailing comment with # inside\n"
                        "#key 3 4\n"
                        "  indented\ttabbed\tx#no space before the comment\n"
                        "last",                      /* no newline at the end */
                    8, 0, err, sizeof err) == 0);
    expect_line(&r, 4, 3, l4);
    expect_line(&r, 5, 3, l5);
    expect_line(&r, 7, 3, l7);
    expect_line(&r, 8, 1, l8);
    CHECK(stance_textline_next(&r) == 0);
    CHECK(stance_textline_next(&r) == 0);                /* end of file stays end of file */
    CHECK(r.line == 8);                            /* the last line at end of file */
    CHECK(stance_textline_fail(&r, "end of file: expected more") == -1);
    STR_EQ(err, at(8, "end of file: expected more"));
    stance_textline_close(&r);
    stance_textline_close(&r);                           /* closing twice is harmless */
}

static void test_empty_and_comment_only_files(void)
{
    char err[256] = "";
    stance_textline_reader r;
    CHECK(open_text(&r, "", 8, 0, err, sizeof err) == 0);
    CHECK(stance_textline_next(&r) == 0);
    CHECK(r.line == 0);
    stance_textline_fail(&r, "end of file: nothing");    /* line 0 is reported as line 1 */
    STR_EQ(err, at(1, "end of file: nothing"));
    stance_textline_close(&r);
    CHECK(open_text(&r, "# only\n\n   # comments\n", 8, 0, err, sizeof err) == 0);
    CHECK(stance_textline_next(&r) == 0);
    CHECK(r.line == 3);
    stance_textline_close(&r);
}

static void test_crlf(void)
{
    static const char *const l1[] = { "a", "b" };
    static const char *const l3[] = { "c" };
    char err[256] = "";
    stance_textline_reader r;
    CHECK(open_text(&r, "a b\r\n\r\nc # x\r\n", 8, 0, err, sizeof err) == 0);
    expect_line(&r, 1, 2, l1);
    expect_line(&r, 3, 1, l3);
    CHECK(stance_textline_next(&r) == 0);
    stance_textline_close(&r);
}

static void test_nul_byte(void)
{
    static const char text[] = "ok 1\nbad\0byte\nafter\n";
    static const char comment[] = "ok\n# a comment \0 with a NUL\n";
    static const char *const l1[] = { "ok", "1" };
    char err[256] = "";
    stance_textline_reader r;
    CHECK(open_n(&r, text, sizeof text - 1, 8, 0, err, sizeof err) == 0);
    expect_line(&r, 1, 2, l1);
    CHECK(stance_textline_next(&r) == -1);
    STR_EQ(err, at(2, "line contains a NUL byte"));
    stance_textline_close(&r);
    /* a NUL byte is refused even inside a comment */
    CHECK(open_n(&r, comment, sizeof comment - 1, 8, 0, err, sizeof err) == 0);
    CHECK(stance_textline_next(&r) == 1);
    CHECK(stance_textline_next(&r) == -1);
    STR_EQ(err, at(2, "line contains a NUL byte"));
    stance_textline_close(&r);
}

static void test_token_count_and_arity(void)
{
    static const char *const kept[] = { "k", "a", "b" };
    char err[256] = "", line[200];
    stance_textline_reader r;
    int i;
    CHECK(open_text(&r, "k a b c d e\nk a b\nv\n", 3, 0, err, sizeof err) == 0);
    CHECK(r.maxtok == 3);
    expect_line(&r, 1, 6, kept);                   /* six counted, three kept */
    CHECK(stance_textline_arity(&r, 5, "A B C D E") == 0);
    CHECK(stance_textline_arity(&r, 2, "A B") == -1);
    STR_EQ(err, at(1, "k: expected 2 fields (k A B), got 5"));
    expect_line(&r, 2, 3, kept);
    CHECK(stance_textline_arity(&r, 2, "A B") == 0);
    CHECK(stance_textline_arity(&r, 1, "A") == -1);
    STR_EQ(err, at(2, "k: expected 1 field (k A), got 2"));
    CHECK(stance_textline_next(&r) == 1);
    CHECK(stance_textline_arity(&r, 3, "X Y Z") == -1);
    STR_EQ(err, at(3, "v: expected 3 fields (v X Y Z), got 0"));
    stance_textline_close(&r);
    /* 20 tokens: STANCE_TL_MAXTOK kept; out-of-range maxtok means STANCE_TL_MAXTOK */
    line[0] = '\0';
    for (i = 0; i < 20; i++) snprintf(line + strlen(line), sizeof line - strlen(line), "t%d ", i);
    CHECK(open_text(&r, line, 0, 0, err, sizeof err) == 0);
    CHECK(r.maxtok == STANCE_TL_MAXTOK);
    CHECK(stance_textline_next(&r) == 1);
    CHECK(r.ntok == 20);
    STR_EQ(r.tok[0], "t0");
    STR_EQ(r.tok[STANCE_TL_MAXTOK - 1], "t15");
    stance_textline_close(&r);
}

static void test_long_line(void)
{
    size_t n = 100000, i;
    char *text = malloc(n + 8), err[256] = "";
    stance_textline_reader r;
    if (!text) { CHECK(!"malloc"); return; }
    memcpy(text, "key ", 4);
    for (i = 4; i < n; i++) text[i] = 'x';
    memcpy(text + n, " 7\n", 4);
    CHECK(open_text(&r, text, 8, 0, err, sizeof err) == 0);
    CHECK(stance_textline_next(&r) == 1);
    CHECK(r.ntok == 3);
    CHECK(strlen(r.tok[1]) == n - 4);
    STR_EQ(r.tok[2], "7");
    stance_textline_close(&r);
    free(text);
}

/* token 1 of "n TOKEN" read as a number with the given flags: 0 and *v, or -1 and err */
static int num_of(const char *token, unsigned flags, double *v, char *err, size_t errlen)
{
    char text[128];
    stance_textline_reader r;
    int rc;
    snprintf(text, sizeof text, "n %s\n", token);
    if (open_text(&r, text, 8, flags, err, errlen) != 0 || stance_textline_next(&r) != 1) return -2;
    rc = stance_textline_num(&r, 1, "X", v);
    stance_textline_close(&r);
    return rc;
}

static void test_numbers_accepted(void)
{
    static const char *const tok[] = { "1e3", "-2.5", "+4", "0", "1.5E-3", ".5", "5.", "-0",
                                       "1e-400" };
    static const double want[] = { 1000.0, -2.5, 4.0, 0.0, 1.5e-3, 0.5, 5.0, 0.0, 0.0 };
    char err[256] = "";
    size_t i;
    for (i = 0; i < sizeof tok / sizeof tok[0]; i++) {
        double v = -99.0;
        int rc = num_of(tok[i], 0, &v, err, sizeof err);
        CHECK_MSG(rc == 0, "\"%s\": %s", tok[i], err);
        CHECK_MSG(v == want[i], "\"%s\" read as %.17g", tok[i], v);
    }
}

static void test_numbers_refused(void)
{
    static const struct { const char *tok; unsigned flags; const char *msg; } c[] = {
        /* characters other than 0123456789+-.eE, in the three wordings */
        { "nan", BOTH, "n: X: expected a finite decimal number, got \"nan\" (not finite)" },
        { "nan", STANCE_TL_FINITE_WORD, "n: X: expected a finite decimal number, got \"nan\"" },
        { "nan", STANCE_TL_NONFINITE_NOTE,
          "n: X: expected a decimal number, got \"nan\" (not finite)" },
        { "nan", 0, "n: X: expected a decimal number, got \"nan\"" },
        { "-inf", BOTH, "n: X: expected a finite decimal number, got \"-inf\" (not finite)" },
        { "Infinity", BOTH,
          "n: X: expected a finite decimal number, got \"Infinity\" (not finite)" },
        { "NaN", STANCE_TL_NONFINITE_NOTE,
          "n: X: expected a decimal number, got \"NaN\" (not finite)" },
        { "nAn", BOTH, "n: X: expected a finite decimal number, got \"nAn\"" },
        { "0x10", BOTH, "n: X: expected a finite decimal number, got \"0x10\"" },
        { "0x10", STANCE_TL_NONFINITE_NOTE, "n: X: expected a decimal number, got \"0x10\"" },
        { "1,5", BOTH, "n: X: expected a finite decimal number, got \"1,5\"" },
        /* the right characters, not a number */
        { "1.2.3", BOTH, "n: X: expected a number, got \"1.2.3\"" },
        { "1e", 0, "n: X: expected a number, got \"1e\"" },
        { "e5", BOTH, "n: X: expected a number, got \"e5\"" },
        { "-", 0, "n: X: expected a number, got \"-\"" },
        { "1-2", 0, "n: X: expected a number, got \"1-2\"" },
        /* a number, not finite */
        { "1e999", BOTH, "n: X: \"1e999\" is not a finite number" },
        { "-1e400", 0, "n: X: \"-1e400\" is not a finite number" },
    };
    char err[256];
    size_t i;
    for (i = 0; i < sizeof c / sizeof c[0]; i++) {
        double v = 42.0;
        err[0] = '\0';
        CHECK_MSG(num_of(c[i].tok, c[i].flags, &v, err, sizeof err) == -1, "\"%s\"", c[i].tok);
        STR_EQ(err, at(1, c[i].msg));
        CHECK(v == 42.0);                          /* left alone */
    }
}

/* an empty token cannot come from a line; a caller's own token can be empty */
static void test_empty_token(void)
{
    char err[256] = "", empty[1] = "";
    stance_textline_reader r;
    double v = 42.0;
    CHECK(open_text(&r, "n 1\n", 8, 0, err, sizeof err) == 0);
    CHECK(stance_textline_next(&r) == 1);
    r.tok[1] = empty;
    CHECK(stance_textline_num(&r, 1, "X", &v) == -1);
    STR_EQ(err, at(1, "n: X: expected a number, got \"\""));
    CHECK(v == 42.0);
    stance_textline_close(&r);
}

static void test_messages(void)
{
    char err[256] = "", small[16], expect[16];
    stance_textline_reader r;
    CHECK(open_text(&r, "a\nb\n", 8, 0, err, sizeof err) == 0);
    CHECK(stance_textline_next(&r) == 1);
    CHECK(stance_textline_next(&r) == 1);
    CHECK(stance_textline_fail(&r, "%s: %d and %s", "kw", 7, "more") == -1);
    STR_EQ(err, at(2, "kw: 7 and more"));
    CHECK(stance_textline_fail_at(&r, 1, "first line") == -1);
    STR_EQ(err, at(1, "first line"));
    CHECK(stance_textline_fail_at(&r, -5, "clamped") == -1);
    STR_EQ(err, at(1, "clamped"));
    /* a short buffer: the message is cut, NUL-terminated, as snprintf would cut it */
    r.err = small;
    r.errlen = sizeof small;
    stance_textline_fail(&r, "a long message that does not fit");
    memcpy(expect, at(2, "a long message that does not fit"), sizeof expect - 1);
    expect[sizeof expect - 1] = '\0';
    STR_EQ(small, expect);
    /* no buffer: nothing written, still -1 */
    r.err = NULL;
    CHECK(stance_textline_fail(&r, "nowhere") == -1);
    r.err = err;
    r.errlen = 0;
    err[0] = 'Z';
    CHECK(stance_textline_fail(&r, "nowhere") == -1);
    CHECK(err[0] == 'Z');
    stance_textline_close(&r);
}

static void test_open(void)
{
    char missing[700], err[800] = "", expect[800];
    stance_textline_reader r;
    snprintf(missing, sizeof missing, "%s/no_such_file.txt", root);
    CHECK(stance_textline_open(&r, missing, 8, 0, err, sizeof err) == -1);
    snprintf(expect, sizeof expect, "%s: cannot open: No such file or directory", missing);
    STR_EQ(err, expect);
    stance_textline_close(&r);                           /* closing a reader that did not open */
    strcpy(err, "untouched");
    CHECK(stance_textline_open(&r, missing, 8, STANCE_TL_OPTIONAL, err, sizeof err) == 1);
    STR_EQ(err, "untouched");
    stance_textline_close(&r);
    /* STANCE_TL_OPTIONAL excuses only a missing file: a folder is refused at open */
    CHECK(stance_textline_open(&r, root, 8, STANCE_TL_OPTIONAL, err, sizeof err) == -1);
    snprintf(expect, sizeof expect, "%s: is a folder, expected a file", root);
    STR_EQ(err, expect);
    stance_textline_close(&r);
}

static void test_read_line_raw(void)
{
    static const char text[] = "a # b\n\nx\0y\nend";
    char err[256] = "";
    stance_textline_reader r;
    CHECK(open_n(&r, text, sizeof text - 1, 8, 0, err, sizeof err) == 0);
    CHECK(stance_textline_read_line(&r) == 1);
    CHECK(r.line == 1 && r.len == 6 && memcmp(r.buf, "a # b\n", 6) == 0);
    CHECK(stance_textline_read_line(&r) == 1);
    CHECK(r.line == 2 && r.len == 1 && r.buf[0] == '\n');
    CHECK(stance_textline_read_line(&r) == 1);
    CHECK(r.line == 3 && r.len == 4 && memcmp(r.buf, "x\0y\n", 4) == 0);
    CHECK(stance_textline_read_line(&r) == 1);
    CHECK(r.line == 4 && r.len == 3 && strcmp(r.buf, "end") == 0);
    CHECK(stance_textline_read_line(&r) == 0);
    CHECK(r.line == 4);
    STR_EQ(err, "");                               /* nothing reported */
    stance_textline_close(&r);
}

int main(void)
{
    if (!mkdtemp(root)) { perror("mkdtemp"); return 2; }
    snprintf(path, sizeof path, "%s/t.txt", root);
    test_tokens_comments_blank_lines();
    test_empty_and_comment_only_files();
    test_crlf();
    test_nul_byte();
    test_token_count_and_arity();
    test_long_line();
    test_numbers_accepted();
    test_numbers_refused();
    test_empty_token();
    test_messages();
    test_open();
    test_read_line_raw();
    unlink(path);
    CHECK_MSG(rmdir(root) == 0, "%s: not empty after the tests", root);
    return check_report("test_textline");
}
