/* stance — the XML writer (src/io/xml_write.h). */
#include "io/xml_write.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* formatted output; a failed write is remembered */
static void out(stance_xmlw *w, const char *fmt, ...)
{
    va_list ap;
    if (w->bad) return;
    va_start(ap, fmt);
    if (vfprintf(w->f, fmt, ap) < 0) w->bad = 1;
    va_end(ap);
}

static void indent(stance_xmlw *w)
{
    int i;
    for (i = 0; i < w->depth; i++) out(w, "\t");
}

/* s with & < > " ' as entities */
static void escaped(stance_xmlw *w, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': out(w, "&amp;"); break;
        case '<': out(w, "&lt;"); break;
        case '>': out(w, "&gt;"); break;
        case '"': out(w, "&quot;"); break;
        case '\'': out(w, "&apos;"); break;
        default: out(w, "%c", *s);
        }
    }
}

static void misuse(stance_xmlw *w, const char *what)
{
    if (!w->problem) w->problem = what;
}

char *stance_xmlw_fmt(double v, char *buf, size_t len)
{
    int p;
    for (p = 15; p <= 17; p++) {
        snprintf(buf, len, "%.*g", p, v);
        if (strtod(buf, NULL) == v) break;
    }
    return buf;
}

void stance_xmlw_begin(stance_xmlw *w, FILE *f)
{
    memset(w, 0, sizeof *w);
    w->f = f;
    out(w, "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n");
}

void stance_xmlw_open_attr(stance_xmlw *w, const char *tag, const char *attr, const char *value)
{
    if (w->depth >= STANCE_XML_MAX_DEPTH) {
        misuse(w, "elements nested too deep");
        return;
    }
    indent(w);
    out(w, "<%s", tag);
    if (attr) {
        out(w, " %s=\"", attr);
        escaped(w, value ? value : "");
        out(w, "\"");
    }
    out(w, ">\n");
    w->open[w->depth++] = tag;
}

void stance_xmlw_open(stance_xmlw *w, const char *tag, const char *name)
{
    stance_xmlw_open_attr(w, tag, name ? "name" : NULL, name);
}

void stance_xmlw_close(stance_xmlw *w)
{
    if (w->depth <= 0) {
        misuse(w, "a close without an open element");
        return;
    }
    w->depth--;
    indent(w);
    out(w, "</%s>\n", w->open[w->depth]);
}

void stance_xmlw_text(stance_xmlw *w, const char *tag, const char *text)
{
    indent(w);
    out(w, "<%s>", tag);
    escaped(w, text);
    out(w, "</%s>\n", tag);
}

void stance_xmlw_nums(stance_xmlw *w, const char *tag, const double *v, int n)
{
    char b[40];
    int i;
    indent(w);
    out(w, "<%s>", tag);
    for (i = 0; i < n; i++) {
        if (!isfinite(v[i])) misuse(w, "a number to write is not finite");
        out(w, "%s%s", i ? " " : "", stance_xmlw_fmt(v[i], b, sizeof b));
    }
    out(w, "</%s>\n", tag);
}

void stance_xmlw_bool(stance_xmlw *w, const char *tag, int v)
{
    stance_xmlw_text(w, tag, v ? "true" : "false");
}

void stance_xmlw_comment(stance_xmlw *w, const char *text)
{
    if (strstr(text, "--")) misuse(w, "a comment holds \"--\"");
    indent(w);
    out(w, "<!--%s-->\n", text);
}

int stance_xmlw_end(stance_xmlw *w, char *err, size_t errlen)
{
    const char *why = w->problem;
    if (!why && w->depth) why = "an element is left open";
    if (!why && (w->bad || ferror(w->f))) why = "a write failed";
    if (!why) return 0;
    if (err && errlen) snprintf(err, errlen, "XML writer: %s", why);
    return -1;
}
