/* stance — a small XML reader (see src/io/xml.h). A single forward pass over the text
 * with an explicit stack of open elements; no recursion anywhere. */
#include "stance/base/error.h"
#include "io/xml.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const char *s;
    size_t len, pos;
    int line;
    const char *fname;
    char *err;
    size_t errlen;
} cursor;

/* the text being collected for one open element */
typedef struct {
    stance_xml_node *node;
    stance_xml_node *last;      /* last child so far */
    size_t tlen, tcap;
} open_elem;

static void fail(cursor *c, int line, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    stance_err_vat(c->err, c->errlen, c->fname, line, fmt, ap);
    va_end(ap);
}

static int is_space(char ch) { return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r'; }

static int is_name_start(unsigned char ch)
{
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || ch == '_' || ch == ':'
           || ch >= 0x80;
}

static int is_name_char(unsigned char ch)
{
    return is_name_start(ch) || (ch >= '0' && ch <= '9') || ch == '-' || ch == '.';
}

/* advance over n bytes, counting lines */
static void advance(cursor *c, size_t n)
{
    size_t end = c->pos + n;
    if (end > c->len) end = c->len;
    for (; c->pos < end; c->pos++)
        if (c->s[c->pos] == '\n') c->line++;
}

static int starts(const cursor *c, const char *lit)
{
    size_t n = strlen(lit);
    return c->len - c->pos >= n && memcmp(c->s + c->pos, lit, n) == 0;
}

/* position of `lit` at or after pos, or len if absent */
static size_t find(const cursor *c, const char *lit)
{
    size_t n = strlen(lit), i;
    if (c->len < n) return c->len;
    for (i = c->pos; i + n <= c->len; i++)
        if (memcmp(c->s + i, lit, n) == 0) return i;
    return c->len;
}

static void skip_space(cursor *c)
{
    while (c->pos < c->len && is_space(c->s[c->pos])) advance(c, 1);
}

/* read a name at the cursor into a new string; NULL if there is none */
static char *read_name(cursor *c)
{
    size_t start = c->pos, n;
    char *r;
    if (c->pos >= c->len || !is_name_start((unsigned char)c->s[c->pos])) return NULL;
    while (c->pos < c->len && is_name_char((unsigned char)c->s[c->pos])) c->pos++;
    n = c->pos - start;
    r = malloc(n + 1);
    if (!r) return NULL;
    memcpy(r, c->s + start, n);
    r[n] = '\0';
    return r;
}

/* append bytes to a growing string */
static int append(char **buf, size_t *len, size_t *cap, const char *src, size_t n)
{
    if (*len + n + 1 > *cap) {
        size_t nc = *cap ? *cap : 16;
        char *nb;
        while (nc < *len + n + 1) nc *= 2;
        nb = realloc(*buf, nc);
        if (!nb) return -1;
        *buf = nb;
        *cap = nc;
    }
    memcpy(*buf + *len, src, n);
    *len += n;
    (*buf)[*len] = '\0';
    return 0;
}

/* decode the entity at the cursor ('&') into out (up to 4 bytes); returns its
 * length in out, or -1 after reporting an error */
static int read_entity(cursor *c, char out[4])
{
    size_t semi, i, n;
    const char *e;
    unsigned long cp = 0;
    for (semi = c->pos + 1; semi < c->len && semi < c->pos + 12; semi++)
        if (c->s[semi] == ';') break;
    if (semi >= c->len || c->s[semi] != ';') {
        fail(c, c->line, "expected an entity (&lt; &gt; &amp; &quot; &apos; &#N;) after '&'");
        return -1;
    }
    e = c->s + c->pos + 1;
    n = semi - c->pos - 1;
    if (n == 2 && !memcmp(e, "lt", 2)) out[0] = '<';
    else if (n == 2 && !memcmp(e, "gt", 2)) out[0] = '>';
    else if (n == 3 && !memcmp(e, "amp", 3)) out[0] = '&';
    else if (n == 4 && !memcmp(e, "quot", 4)) out[0] = '"';
    else if (n == 4 && !memcmp(e, "apos", 4)) out[0] = '\'';
    else if (n >= 2 && e[0] == '#') {
        int hex = e[1] == 'x';
        size_t k = hex ? 2 : 1;
        if (k >= n) goto bad;
        for (i = k; i < n; i++) {
            char ch = e[i];
            int d;
            if (ch >= '0' && ch <= '9') d = ch - '0';
            else if (hex && ch >= 'a' && ch <= 'f') d = ch - 'a' + 10;
            else if (hex && ch >= 'A' && ch <= 'F') d = ch - 'A' + 10;
            else goto bad;
            cp = cp * (hex ? 16u : 10u) + (unsigned long)d;
            if (cp > 0x10FFFFul) goto bad;
        }
        if (cp == 0 || (cp >= 0xD800ul && cp <= 0xDFFFul)) goto bad;
        advance(c, n + 2);
        if (cp < 0x80) { out[0] = (char)cp; return 1; }
        if (cp < 0x800) {
            out[0] = (char)(0xC0 | (cp >> 6));
            out[1] = (char)(0x80 | (cp & 0x3F));
            return 2;
        }
        if (cp < 0x10000ul) {
            out[0] = (char)(0xE0 | (cp >> 12));
            out[1] = (char)(0x80 | ((cp >> 6) & 0x3F));
            out[2] = (char)(0x80 | (cp & 0x3F));
            return 3;
        }
        out[0] = (char)(0xF0 | (cp >> 18));
        out[1] = (char)(0x80 | ((cp >> 12) & 0x3F));
        out[2] = (char)(0x80 | ((cp >> 6) & 0x3F));
        out[3] = (char)(0x80 | (cp & 0x3F));
        return 4;
    } else goto bad;
    advance(c, n + 2);
    return 1;
bad:
    fail(c, c->line, "unknown or invalid entity '&%.*s;' (expected &lt; &gt; &amp; &quot; &apos; &#N; &#xH;)",
         (int)n, e);
    return -1;
}

static void free_node_fields(stance_xml_node *n)
{
    int i;
    for (i = 0; i < n->nattr; i++) {
        free(n->attr[i].name);
        free(n->attr[i].value);
    }
    free(n->attr);
    free(n->name);
    free(n->text);
    free(n);
}

void stance_xml_free(stance_xml_node *root)
{
    stance_xml_node *cur = root;
    if (!root) return;
    root->next = NULL;   /* siblings of the root are not ours */
    while (cur) {
        stance_xml_node *nxt;
        if (cur->child) {
            /* splice the children in right after cur: they are freed next */
            stance_xml_node *last = cur->child;
            while (last->next) last = last->next;
            last->next = cur->next;
            cur->next = cur->child;
            cur->child = NULL;
        }
        nxt = cur->next;
        free_node_fields(cur);
        cur = nxt;
    }
}

/* ------------------------------------------------------------ copy, append */

static char *dup_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *r = malloc(n);
    if (r) memcpy(r, s, n);
    return r;
}

/* n's name, line, text and attributes, unlinked; NULL if out of memory */
static stance_xml_node *copy_fields(const stance_xml_node *n)
{
    stance_xml_node *c = calloc(1, sizeof *c);
    int i;
    if (!c) return NULL;
    c->line = n->line;
    c->name = dup_str(n->name);
    c->text = dup_str(n->text);
    if (n->nattr > 0) c->attr = calloc((size_t)n->nattr, sizeof *c->attr);
    if (!c->name || !c->text || (n->nattr > 0 && !c->attr)) {
        free_node_fields(c);
        return NULL;
    }
    for (i = 0; i < n->nattr; i++) {
        c->attr[i].name = dup_str(n->attr[i].name);
        c->attr[i].value = dup_str(n->attr[i].value);
        c->nattr = i + 1;
        if (!c->attr[i].name || !c->attr[i].value) {
            free_node_fields(c);
            return NULL;
        }
    }
    return c;
}

void stance_xml_append(stance_xml_node *parent, stance_xml_node *child)
{
    stance_xml_node **at = &parent->child;
    while (*at) at = &(*at)->next;
    *at = child;
    child->parent = parent;
    child->next = NULL;
    parent->nchild++;
}

stance_xml_node *stance_xml_copy(const stance_xml_node *n)
{
    const stance_xml_node *src = n;
    stance_xml_node *root = copy_fields(n), *dst = root, *c;
    if (!root) return NULL;
    /* walk the source in document order, the copy alongside (no recursion) */
    for (;;) {
        if (src->child) {
            src = src->child;
            if (!(c = copy_fields(src))) break;
            stance_xml_append(dst, c);
            dst = c;
            continue;
        }
        while (src != n && !src->next) {
            src = src->parent;
            dst = dst->parent;
        }
        if (src == n) return root;
        src = src->next;
        if (!(c = copy_fields(src))) break;
        stance_xml_append(dst->parent, c);
        dst = c;
    }
    stance_xml_free(root);
    return NULL;
}

/* read the attributes and the end of a start tag; *empty = 1 for "/>" */
static int read_attributes(cursor *c, stance_xml_node *n, int *empty)
{
    int cap = 0;
    for (;;) {
        size_t before = c->pos;
        char *aname, *val = NULL;
        size_t vlen = 0, vcap = 0;
        char q;
        int i, line;
        skip_space(c);
        if (c->pos >= c->len) {
            fail(c, c->line, "unexpected end of file in the start tag of <%s> (line %d)", n->name, n->line);
            return -1;
        }
        if (c->s[c->pos] == '>') { advance(c, 1); *empty = 0; return 0; }
        if (starts(c, "/>")) { advance(c, 2); *empty = 1; return 0; }
        if (c->pos == before) {
            fail(c, c->line, "expected whitespace, '>' or '/>' in the start tag of <%s>", n->name);
            return -1;
        }
        line = c->line;
        aname = read_name(c);
        if (!aname) {
            fail(c, c->line, "expected an attribute name, '>' or '/>' in the start tag of <%s>", n->name);
            return -1;
        }
        for (i = 0; i < n->nattr; i++)
            if (!strcmp(n->attr[i].name, aname)) {
                fail(c, line, "duplicate attribute '%s' in <%s>", aname, n->name);
                free(aname);
                return -1;
            }
        skip_space(c);
        if (c->pos >= c->len || c->s[c->pos] != '=') {
            fail(c, c->line, "expected '=' after attribute name '%s'", aname);
            free(aname);
            return -1;
        }
        advance(c, 1);
        skip_space(c);
        if (c->pos >= c->len || (c->s[c->pos] != '"' && c->s[c->pos] != '\'')) {
            fail(c, c->line, "expected a quoted value for attribute '%s'", aname);
            free(aname);
            return -1;
        }
        q = c->s[c->pos];
        advance(c, 1);
        if (append(&val, &vlen, &vcap, "", 0)) goto oom;
        for (;;) {
            char ch, ent[4];
            int k;
            if (c->pos >= c->len) {
                fail(c, line, "unterminated value of attribute '%s'", aname);
                free(aname);
                free(val);
                return -1;
            }
            ch = c->s[c->pos];
            if (ch == q) { advance(c, 1); break; }
            if (ch == '<') {
                fail(c, c->line, "'<' in the value of attribute '%s' (write &lt;)", aname);
                free(aname);
                free(val);
                return -1;
            }
            if (ch == '&') {
                k = read_entity(c, ent);
                if (k < 0) { free(aname); free(val); return -1; }
                if (append(&val, &vlen, &vcap, ent, (size_t)k)) goto oom;
                continue;
            }
            if (append(&val, &vlen, &vcap, &ch, 1)) goto oom;
            advance(c, 1);
        }
        if (n->nattr == cap) {
            int nc = cap ? 2 * cap : 4;
            stance_xml_attr *na = realloc(n->attr, (size_t)nc * sizeof *na);
            if (!na) goto oom;
            n->attr = na;
            cap = nc;
        }
        n->attr[n->nattr].name = aname;
        n->attr[n->nattr].value = val;
        n->nattr++;
        continue;
    oom:
        free(aname);
        free(val);
        fail(c, c->line, "out of memory");
        return -1;
    }
}

/* the pass in progress: where it is, and the open elements */
typedef struct {
    cursor c;
    open_elem stack[STANCE_XML_MAX_DEPTH];
    int depth;
    stance_xml_node *root;
    size_t doc_start;            /* after a byte order mark: where <?xml may stand */
} parser;

/* <?...?>, <!--...-->, and the <! declarations we refuse; the cursor is on '<' */
static int read_markup(parser *P, int line)
{
    cursor *c = &P->c;
    size_t e;
    if (starts(c, "<?")) {
        e = find(c, "?>");
        if (e >= c->len) {
            fail(c, line, "unterminated processing instruction (expected '?>')");
            return -1;
        }
        if (c->len - c->pos >= 6 && !memcmp(c->s + c->pos, "<?xml", 5)
            && (is_space(c->s[c->pos + 5]) || c->s[c->pos + 5] == '?') && c->pos != P->doc_start) {
            fail(c, line, "the <?xml ...?> declaration must be at the very start of the file");
            return -1;
        }
        advance(c, e + 2 - c->pos);
        return 0;
    }
    if (starts(c, "<!--")) {
        advance(c, 4);
        e = find(c, "-->");
        if (e >= c->len) {
            fail(c, line, "unterminated comment (expected '-->')");
            return -1;
        }
        advance(c, e + 3 - c->pos);
        return 0;
    }
    if (starts(c, "<![CDATA[")) fail(c, line, "CDATA sections are not supported");
    else fail(c, line, "DOCTYPE and other <! declarations are not supported");
    return -1;
}

/* </name>, which must close the innermost open element; the cursor is on '<' */
static int read_end_tag(parser *P, int line)
{
    cursor *c = &P->c;
    stance_xml_node *top;
    char *name;
    advance(c, 2);
    name = read_name(c);
    if (!name) {
        fail(c, c->line, "expected an element name after '</'");
        return -1;
    }
    if (P->depth == 0) {
        fail(c, line, "end tag </%s> without a matching start tag", name);
        free(name);
        return -1;
    }
    top = P->stack[P->depth - 1].node;
    if (strcmp(name, top->name)) {
        fail(c, line, "expected </%s> (element opened at line %d), got </%s>",
             top->name, top->line, name);
        free(name);
        return -1;
    }
    free(name);
    skip_space(c);
    if (c->pos >= c->len || c->s[c->pos] != '>') {
        fail(c, c->line, "expected '>' to close the end tag </%s>", top->name);
        return -1;
    }
    advance(c, 1);
    P->depth--;
    return 0;
}

/* <name attr="..."> or <name .../>: a new node, linked in as the root or as the last
 * child of the innermost open element, and opened unless empty; the cursor is on '<' */
static int read_start_tag(parser *P, int line)
{
    cursor *c = &P->c;
    stance_xml_node *n;
    int empty = 0;
    if (P->depth == 0 && P->root) {
        fail(c, line, "content after the root element <%s> (a document has one root)",
             P->root->name);
        return -1;
    }
    if (P->depth >= STANCE_XML_MAX_DEPTH) {
        fail(c, line, "elements nested deeper than %d levels", STANCE_XML_MAX_DEPTH);
        return -1;
    }
    advance(c, 1);
    n = calloc(1, sizeof *n);
    if (!n) {
        fail(c, line, "out of memory");
        return -1;
    }
    n->line = line;
    n->name = read_name(c);
    n->text = malloc(1);
    if (!n->name || !n->text) {
        if (!n->name) fail(c, line, "expected an element name after '<'");
        else fail(c, line, "out of memory");
        free_node_fields(n);
        return -1;
    }
    n->text[0] = '\0';
    /* link it in before reading attributes so that errors free it */
    if (P->depth == 0) P->root = n;
    else {
        open_elem *p = &P->stack[P->depth - 1];
        n->parent = p->node;
        if (p->last) p->last->next = n;
        else p->node->child = n;
        p->last = n;
        p->node->nchild++;
    }
    if (read_attributes(c, n, &empty)) return -1;
    if (!empty) {
        open_elem *t = &P->stack[P->depth++];
        t->node = n;
        t->last = NULL;
        t->tlen = 0;
        t->tcap = 1;
    }
    return 0;
}

/* character data: outside the root only white space; inside, an entity or a run of
 * plain characters appended to the innermost element's text */
static int read_text(parser *P)
{
    cursor *c = &P->c;
    open_elem *t;
    int bad;
    if (P->depth == 0) {
        if (!is_space(c->s[c->pos])) {
            fail(c, c->line, P->root ? "text after the root element <%s>"
                                     : "expected '<' (text before the root element)",
                 P->root ? P->root->name : "");
            return -1;
        }
        advance(c, 1);
        return 0;
    }
    t = &P->stack[P->depth - 1];
    if (c->s[c->pos] == '&') {
        char ent[4];
        int k = read_entity(c, ent);
        if (k < 0) return -1;
        bad = append(&t->node->text, &t->tlen, &t->tcap, ent, (size_t)k);
    } else {
        size_t start = c->pos;
        while (c->pos < c->len && c->s[c->pos] != '<' && c->s[c->pos] != '&' && c->s[c->pos] != '\0') {
            if (c->s[c->pos] == '\n') c->line++;
            c->pos++;
        }
        bad = append(&t->node->text, &t->tlen, &t->tcap, c->s + start, c->pos - start);
    }
    if (bad) fail(c, c->line, "out of memory");
    return bad ? -1 : 0;
}

/* one piece of the document at the cursor */
static int read_next(parser *P)
{
    cursor *c = &P->c;
    int line = c->line;
    if (c->s[c->pos] == '\0') {
        fail(c, c->line, "NUL byte in the text");
        return -1;
    }
    if (c->s[c->pos] != '<') return read_text(P);
    if (starts(c, "<?") || starts(c, "<!")) return read_markup(P, line);
    if (starts(c, "</")) return read_end_tag(P, line);
    return read_start_tag(P, line);
}

stance_xml_node *stance_xml_parse(const char *text, size_t len, const char *fname,
                                  char *err, size_t errlen)
{
    parser P;
    int bad = 0;

    memset(&P, 0, sizeof P);
    P.c.s = text;
    P.c.len = len;
    P.c.line = 1;
    P.c.fname = fname ? fname : "(xml)";
    P.c.err = err;
    P.c.errlen = errlen;
    if (err && errlen) err[0] = '\0';
    if (len >= 3 && !memcmp(text, "\xEF\xBB\xBF", 3)) P.c.pos = 3;   /* UTF-8 byte order mark */
    P.doc_start = P.c.pos;
    while (!bad && P.c.pos < P.c.len) bad = read_next(&P);
    if (!bad && P.depth > 0) {
        stance_xml_node *top = P.stack[P.depth - 1].node;
        fail(&P.c, P.c.line, "unexpected end of file: element <%s> opened at line %d is not closed",
             top->name, top->line);
        bad = 1;
    }
    if (!bad && !P.root) fail(&P.c, P.c.line, "no root element");
    if (bad) stance_xml_free(P.root);
    return bad ? NULL : P.root;
}

stance_xml_node *stance_xml_load(const char *path, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    size_t len = 0, cap = 0;
    stance_xml_node *root;
    if (!f) {
        if (err && errlen) snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    for (;;) {
        size_t got;
        if (cap - len < 65536) {
            size_t nc = cap ? 2 * cap : 65536;
            char *nb = realloc(buf, nc);
            if (!nb) {
                if (err && errlen) snprintf(err, errlen, "%s: out of memory", path);
                free(buf);
                fclose(f);
                return NULL;
            }
            buf = nb;
            cap = nc;
        }
        got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0) break;
    }
    if (ferror(f)) {
        if (err && errlen) snprintf(err, errlen, "%s: read error", path);
        free(buf);
        fclose(f);
        return NULL;
    }
    fclose(f);
    root = stance_xml_parse(buf, len, path, err, errlen);
    free(buf);
    return root;
}

const char *stance_xml_attr_get(const stance_xml_node *n, const char *name)
{
    int i;
    for (i = 0; i < n->nattr; i++)
        if (!strcmp(n->attr[i].name, name)) return n->attr[i].value;
    return NULL;
}

stance_xml_node *stance_xml_child(const stance_xml_node *n, const char *name)
{
    stance_xml_node *k;
    for (k = n->child; k; k = k->next)
        if (!strcmp(k->name, name)) return k;
    return NULL;
}
