/* stance — a small XML writer: the counterpart of xml.h, enough for OpenSim .osim files.
 *
 * Elements are opened and closed in order (a stack of at most STANCE_XML_MAX_DEPTH open
 * elements), one per line, indented by one tab per level as OpenSim writes them. Text
 * and attribute values are escaped (& < > " '). Numbers are written with the fewest of
 * 15, 16 or 17 significant digits that read back to the same double (strtod), so every
 * number written reads back bit for bit; a non-finite number is an error.
 *
 * The writer never stops half-way: a write error, a non-finite number or a mismatched
 * close is remembered and reported by stance_xmlw_end. */
#ifndef STANCE_XML_WRITE_H
#define STANCE_XML_WRITE_H

#include <stddef.h>
#include <stdio.h>

#include "io/xml.h"

typedef struct stance_xmlw {
    FILE *f;
    int depth;                                  /* open elements                     */
    const char *open[STANCE_XML_MAX_DEPTH];     /* their names (caller-owned strings) */
    int bad;                                    /* a write failed                    */
    const char *problem;                        /* the first misuse, or NULL         */
} stance_xmlw;

/* start a document on f: the <?xml ...?> declaration */
void stance_xmlw_begin(stance_xmlw *w, FILE *f);

/* <tag> or <tag name="NAME"> (name NULL: no attribute); tag must outlive the element */
void stance_xmlw_open(stance_xmlw *w, const char *tag, const char *name);

/* <tag attr="value"> with one attribute of any name */
void stance_xmlw_open_attr(stance_xmlw *w, const char *tag, const char *attr, const char *value);

/* </tag> of the innermost open element */
void stance_xmlw_close(stance_xmlw *w);

/* <tag>text</tag> (text escaped; "" gives <tag></tag>) */
void stance_xmlw_text(stance_xmlw *w, const char *tag, const char *text);

/* <tag>v0 v1 ...</tag>: n numbers, space separated */
void stance_xmlw_nums(stance_xmlw *w, const char *tag, const double *v, int n);

/* <tag>true</tag> or <tag>false</tag> */
void stance_xmlw_bool(stance_xmlw *w, const char *tag, int v);

/* <!--text--> (text must not contain "--") */
void stance_xmlw_comment(stance_xmlw *w, const char *text);

/* v with the fewest of 15/16/17 significant digits that reads back exactly, into
 * buf (at least 32 bytes); returns buf */
char *stance_xmlw_fmt(double v, char *buf, size_t len);

/* finish: 0, or -1 with a message (a write failed, an element left open, a bad number or
 * a misuse) in err. Does not close f. */
int stance_xmlw_end(stance_xmlw *w, char *err, size_t errlen);

#endif
