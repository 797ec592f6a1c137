/* stance — a tokenizing reader for our plain-text parameter files (the model folder,
 * contact and mesh files, controller, groups and u_ff files, posture files; formats in
 * params/README.md).
 *
 * What those files share: '#' starts a comment that runs to the end of the line; a line
 * is cut into tokens at white space (space, \t, \r, \n, \v, \f); a line without tokens
 * is skipped; the first token is the keyword; a line with a NUL byte is an error.
 * Every message reads "PATH:LINE: what was expected" and goes into the caller's buffer;
 * every function that reports one returns -1, so that a parser can end with
 * `return stance_textline_fail(r, ...)`.
 *
 * Where the parsers differ they keep their own behaviour through stance_textline_open's
 * arguments: how many tokens a line keeps, whether a missing file is an error, and the
 * words of the message for a malformed number. */
#ifndef STANCE_TEXTLINE_H
#define STANCE_TEXTLINE_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_TL_MAXTOK 16     /* the most tokens a line can keep */

/* flags of stance_textline_open */
#define STANCE_TL_OPTIONAL       1u  /* a missing file: return 1, no message */
#define STANCE_TL_FINITE_WORD    2u  /* a malformed number: "expected a finite decimal
                                        number" (else "expected a decimal number") */
#define STANCE_TL_NONFINITE_NOTE 4u  /* ... and " (not finite)" after it if it spells nan
                                        or inf */

typedef struct {
    FILE       *f;
    const char *path;     /* the caller's string, borrowed until stance_textline_close */
    char       *buf;      /* the current line; cut into tokens by stance_textline_next */
    size_t      cap;      /* allocated size of buf */
    size_t      len;      /* bytes read for the line, its newline and any NUL counted */
    int         line;     /* current line number (the last line at end of file) */
    int         maxtok;   /* tokens kept per line, 1..STANCE_TL_MAXTOK */
    unsigned    flags;    /* STANCE_TL_* */
    int         ntok;     /* tokens on the line, keyword included; may be more than
                             maxtok: the extra ones are counted, not kept */
    char       *tok[STANCE_TL_MAXTOK];
    char       *err;      /* the caller's message buffer (may be NULL) */
    size_t      errlen;
} stance_textline_reader;

/* Open path for reading; lines keep maxtok tokens (STANCE_TL_MAXTOK if maxtok is out of
 * 1..STANCE_TL_MAXTOK). Returns 0; 1 if the file does not exist and flags has
 * STANCE_TL_OPTIONAL; -1 with "PATH: cannot open: REASON". path must stay valid until
 * stance_textline_close; r can be closed whatever this returned. */
int stance_textline_open(stance_textline_reader *r, const char *path, int maxtok, unsigned flags,
                   char *err, size_t errlen);

/* Close the file and free the line buffer; the messages can still name the file. */
void stance_textline_close(stance_textline_reader *r);

/* The next line as it is, into buf and len (no comment stripping, no tokens, no checks):
 * 1; end of file: 0; read error: -1, with nothing reported and errno from the read. For
 * a parser that cuts its lines itself. */
int stance_textline_read_line(stance_textline_reader *r);

/* The next line with tokens, cut into tok and ntok: 1; end of file: 0; error (read
 * error, NUL byte): -1. */
int stance_textline_next(stance_textline_reader *r);

/* "PATH:LINE: " and the message, for the current line (stance_textline_fail) or a given one
 * (a line number below 1 is reported as 1). Returns -1. */
int stance_textline_fail(stance_textline_reader *r, const char *fmt, ...);
int stance_textline_fail_at(stance_textline_reader *r, int line, const char *fmt, ...);

/* Exactly n fields after the keyword, else "KW: expected N fields (KW FIELDS), got M". */
int stance_textline_arity(stance_textline_reader *r, int n, const char *fields);

/* Token i as a finite decimal number: only the characters 0123456789+-.eE, all of the
 * token read by strtod, and finite (so no hexadecimal, nan, inf or overflow). what
 * names the field in the message. Returns 0 and sets *v, or -1. */
int stance_textline_num(stance_textline_reader *r, int i, const char *what, double *v);

#ifdef __cplusplus
}
#endif

#endif
