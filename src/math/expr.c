/* stance — Lepton-syntax expressions compiled to a flat postfix program
 * (include/stance/math/expr.h). A precedence-climbing parser writes the program as it
 * reads; constant operands are folded as soon as their operator is written. */
#include "stance/math/expr.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* instructions; CONST pushes val, VAR pushes x[val], POWI raises to the integer val */
enum {
    OP_CONST = 0, OP_VAR, OP_NEG, OP_POWI,
    /* functions of one argument, in the order of the names below */
    OP_SQRT, OP_EXP, OP_LOG, OP_SIN, OP_COS, OP_SEC, OP_CSC, OP_TAN, OP_COT, OP_ASIN,
    OP_ACOS, OP_ATAN, OP_SINH, OP_COSH, OP_TANH, OP_ERF, OP_ERFC, OP_STEP, OP_DELTA,
    OP_SQUARE, OP_CUBE, OP_RECIP, OP_ABS,
    /* of two */
    OP_MIN, OP_MAX, OP_ADD, OP_SUB, OP_MUL, OP_DIV, OP_POW
};

static const char *const fn_name[] = { "sqrt", "exp", "log", "sin", "cos", "sec", "csc",
                                       "tan", "cot", "asin", "acos", "atan", "sinh", "cosh",
                                       "tanh", "erf", "erfc", "step", "delta", "square", "cube",
                                       "recip", "abs", "min", "max" };
#define NFN ((int)(sizeof fn_name / sizeof fn_name[0]))

static int nargs(int op)
{
    if (op <= OP_VAR) return 0;
    return op < OP_MIN ? 1 : 2;
}

/* x^e by repeated squaring, as Lepton's PowerConstant */
static double powi(double x, int e)
{
    double r = 1.0;
    if (e < 0) {
        e = -e;
        x = 1.0 / x;
    }
    while (e != 0) {
        if (e & 1) r *= x;
        x *= x;
        e >>= 1;
    }
    return r;
}

static double apply1(int op, double a, double v)
{
    switch (op) {
    case OP_NEG: return -a;
    case OP_POWI: return powi(a, (int)v);
    case OP_SQRT: return sqrt(a);
    case OP_EXP: return exp(a);
    case OP_LOG: return log(a);
    case OP_SIN: return sin(a);
    case OP_COS: return cos(a);
    case OP_SEC: return 1.0 / cos(a);
    case OP_CSC: return 1.0 / sin(a);
    case OP_TAN: return tan(a);
    case OP_COT: return 1.0 / tan(a);
    case OP_ASIN: return asin(a);
    case OP_ACOS: return acos(a);
    case OP_ATAN: return atan(a);
    case OP_SINH: return sinh(a);
    case OP_COSH: return cosh(a);
    case OP_TANH: return tanh(a);
    case OP_ERF: return erf(a);
    case OP_ERFC: return erfc(a);
    case OP_STEP: return a >= 0.0 ? 1.0 : 0.0;
    case OP_DELTA: return a == 0.0 ? 1.0 : 0.0;
    case OP_SQUARE: return a * a;
    case OP_CUBE: return a * a * a;
    case OP_RECIP: return 1.0 / a;
    default: return fabs(a);   /* OP_ABS */
    }
}

static double apply2(int op, double a, double b)
{
    switch (op) {
    case OP_MIN: return b < a ? b : a;
    case OP_MAX: return b > a ? b : a;
    case OP_ADD: return a + b;
    case OP_SUB: return a - b;
    case OP_MUL: return a * b;
    case OP_DIV: return a / b;
    default: return pow(a, b);  /* OP_POW */
    }
}

double stance_expr_eval(const int *code, const double *val, int n, const double *x)
{
    double st[STANCE_EXPR_STACK];
    int i, sp = 0;
    for (i = 0; i < n; i++) {
        int op = code[i];
        if (op == OP_CONST) st[sp++] = val[i];
        else if (op == OP_VAR) st[sp++] = x[(int)val[i]];
        else if (op < OP_MIN) st[sp - 1] = apply1(op, st[sp - 1], val[i]);
        else {
            sp--;
            st[sp - 1] = apply2(op, st[sp - 1], st[sp]);
        }
    }
    return sp > 0 ? st[0] : 0.0;
}

/* ------------------------------------------------------------------ compiler */

typedef struct {
    const char *s;
    int len, i;                   /* text, its length, the next character */
    const char *const *var;
    int nvar;
    int *code;
    double *val;
    int cap, n;
    int nest;
    int pos;                      /* 1-based character of the first error, 0 = none */
    char *why;
    size_t whylen;
} parser;

static int fail(parser *p, int at, const char *fmt, ...)
{
    va_list ap;
    if (p->pos) return -1;
    p->pos = at + 1;
    if (p->why && p->whylen) {
        va_start(ap, fmt);
        vsnprintf(p->why, p->whylen, fmt, ap);
        va_end(ap);
    }
    return -1;
}

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

static int is_digit(char c) { return c >= '0' && c <= '9'; }

static int op_char(char c)
{
    return c == '+' || c == '-' || c == '*' || c == '/' || c == '^';
}

static void skip_space(parser *p)
{
    while (p->i < p->len && is_space(p->s[p->i])) p->i++;
}

static int emit(parser *p, int op, double v, int at)
{
    if (p->n >= p->cap) return fail(p, at, "too long: more than %d instructions", p->cap);
    p->code[p->n] = op;
    p->val[p->n] = v;
    p->n++;
    return 0;
}

/* a unary instruction after its operand, folded if the operand is a constant */
static int emit1(parser *p, int op, double v, int at)
{
    if (p->code[p->n - 1] == OP_CONST) {
        p->val[p->n - 1] = apply1(op, p->val[p->n - 1], v);
        return 0;
    }
    return emit(p, op, v, at);
}

/* a binary instruction after its operands (the left one from lstart, the right one from
 * rstart), folded if both are constants; x^C, 0^y and 1^y as Lepton simplifies them */
static int emit2(parser *p, int op, int lstart, int rstart, int at)
{
    int rc = rstart == p->n - 1 && p->code[rstart] == OP_CONST;
    int lc = lstart == rstart - 1 && p->code[lstart] == OP_CONST;
    if (lc && rc) {
        p->val[lstart] = apply2(op, p->val[lstart], p->val[rstart]);
        p->n--;
        return 0;
    }
    if (op == OP_POW && lc && (p->val[lstart] == 0.0 || p->val[lstart] == 1.0)) {
        p->n = lstart + 1;
        return 0;
    }
    if (op == OP_POW && rc) {
        double c = p->val[rstart];
        if (c == floor(c) && fabs(c) <= 1073741824.0) {
            p->code[rstart] = OP_POWI;
            return 0;
        }
        if (c == 0.5) {
            p->code[rstart] = OP_SQRT;
            p->val[rstart] = 0.0;
            return 0;
        }
    }
    return emit(p, op, 0.0, at);
}

static int parse_prec(parser *p, int prec);

/* a number token at p->i: Lepton's (digits, one '.', one e/E with an optional sign) */
static int number(parser *p)
{
    int a = p->i, j = p->i, dot = 0, ex = 0;
    char buf[64], *end;
    double v;
    for (; j < p->len; j++) {
        char c = p->s[j];
        if (is_digit(c)) continue;
        if (c == '.' && !dot && !ex) { dot = 1; continue; }
        if ((c == 'e' || c == 'E') && !ex) {
            ex = 1;
            if (j + 1 < p->len && (p->s[j + 1] == '+' || p->s[j + 1] == '-')) j++;
            continue;
        }
        break;
    }
    if (j - a >= (int)sizeof buf) return fail(p, a, "number too long");
    memcpy(buf, p->s + a, (size_t)(j - a));
    buf[j - a] = '\0';
    v = strtod(buf, &end);
    if (end != buf + (j - a) || !isfinite(v)) return fail(p, a, "malformed number '%s'", buf);
    p->i = j;
    return emit(p, OP_CONST, v, a);
}

/* a name (variable, or function before its '(') at p->i: up to an operator, a comma, a
 * parenthesis or white space */
static int name_end(const parser *p)
{
    int j = p->i;
    while (j < p->len) {
        char c = p->s[j];
        if (op_char(c) || c == ',' || c == '(' || c == ')' || is_space(c)) break;
        j++;
    }
    return j;
}

static int variable(parser *p, int a, int e)
{
    int k;
    char list[256];
    size_t used = 0;
    for (k = 0; k < p->nvar; k++)
        if ((int)strlen(p->var[k]) == e - a && !memcmp(p->var[k], p->s + a, (size_t)(e - a))) {
            p->i = e;
            return emit(p, OP_VAR, (double)k, a);
        }
    list[0] = '\0';
    for (k = 0; k < p->nvar && used + 2 < sizeof list; k++) {
        int w = snprintf(list + used, sizeof list - used, "%s%s", k ? ", " : "", p->var[k]);
        if (w < 0) break;
        used += (size_t)w;
        if (used >= sizeof list) used = sizeof list - 1;
    }
    return fail(p, a, "unknown variable '%.*s' (expected %s)", e - a > 40 ? 40 : e - a, p->s + a,
                p->nvar ? list : "none");
}

/* name( args ) at a..e, p->i on the '(' */
static int function(parser *p, int a, int e)
{
    int f, nargs_got = 0, want, start[2] = { 0, 0 };
    for (f = 0; f < NFN; f++)
        if ((int)strlen(fn_name[f]) == e - a && !memcmp(fn_name[f], p->s + a, (size_t)(e - a))) break;
    if (f == NFN)
        return fail(p, a, "unknown function '%.*s'", e - a > 40 ? 40 : e - a, p->s + a);
    want = OP_SQRT + f >= OP_MIN ? 2 : 1;
    p->i++;   /* the '(' */
    for (;;) {
        if (nargs_got < 2) start[nargs_got] = p->n;
        if (parse_prec(p, 0)) return -1;
        nargs_got++;
        skip_space(p);
        if (p->i < p->len && p->s[p->i] == ',') { p->i++; continue; }
        break;
    }
    if (p->i >= p->len || p->s[p->i] != ')')
        return fail(p, p->i < p->len ? p->i : a, "unbalanced parentheses: '%.*s(' is not closed",
                    e - a, p->s + a);
    if (nargs_got != want)
        return fail(p, a, "%s takes %d argument%s, got %d", fn_name[f], want, want > 1 ? "s" : "",
                    nargs_got);
    p->i++;
    if (want == 1) return emit1(p, OP_SQRT + f, 0.0, a);
    return emit2(p, OP_SQRT + f, start[0], start[1], a);
}

/* a number, variable, function call, parenthesised expression or negation */
static int primary(parser *p)
{
    int a;
    skip_space(p);
    a = p->i;
    if (a >= p->len) return fail(p, p->len > 0 ? p->len - 1 : 0, "unexpected end of the expression");
    if (++p->nest > STANCE_EXPR_NEST) return fail(p, a, "nested more than %d deep", STANCE_EXPR_NEST);
    {
        char c = p->s[a];
        int rc;
        if (c == '(') {
            p->i++;
            if (parse_prec(p, 0)) return -1;
            skip_space(p);
            if (p->i >= p->len || p->s[p->i] != ')')
                return fail(p, p->i < p->len ? p->i : a, "unbalanced parentheses: the '(' at character %d is not "
                            "closed", a + 1);
            p->i++;
            rc = 0;
        } else if (c == '-') {
            p->i++;
            rc = parse_prec(p, 2);
            if (!rc) rc = emit1(p, OP_NEG, 0.0, a);
        } else if (c == '.' || is_digit(c)) {
            rc = number(p);
        } else if (op_char(c) || c == ',' || c == ')') {
            rc = fail(p, a, "unexpected '%c' (expected a number, a variable, a function or '(')", c);
        } else {
            int e = name_end(p);
            if (e < p->len && p->s[e] == '(') {
                p->i = e;
                rc = function(p, a, e);
            } else
                rc = variable(p, a, e);
        }
        p->nest--;
        return rc;
    }
}

/* an expression whose binary operators bind at least as tightly as prec (+ - 0, * / 1,
 * ^ 3; the operand of a unary minus is read at 2) */
static int parse_prec(parser *p, int prec)
{
    int start = p->n;
    if (primary(p)) return -1;
    for (;;) {
        int at, opp, right, op, rstart;
        char c;
        skip_space(p);
        if (p->i >= p->len || !op_char(p->s[p->i])) return 0;
        at = p->i;
        c = p->s[at];
        opp = (c == '+' || c == '-') ? 0 : (c == '^' ? 3 : 1);
        if (opp < prec) return 0;
        p->i++;
        right = c == '^' ? opp : opp + 1;   /* ^ associates to the right */
        rstart = p->n;
        if (parse_prec(p, right)) return -1;
        op = c == '+' ? OP_ADD : c == '-' ? OP_SUB : c == '*' ? OP_MUL : c == '/' ? OP_DIV : OP_POW;
        if (emit2(p, op, start, rstart, at)) return -1;
    }
}

int stance_expr_compile(const char *text, int len, const char *const *var, int nvar,
                        int *code, double *val, int cap, int *n, int *pos, char *why,
                        size_t whylen)
{
    parser p;
    int i, sp = 0, deepest = 0;
    memset(&p, 0, sizeof p);
    p.s = text;
    p.len = len < 0 ? (int)strlen(text) : len;
    p.var = var;
    p.nvar = nvar;
    p.code = code;
    p.val = val;
    p.cap = cap;
    p.why = why;
    p.whylen = whylen;
    *n = 0;
    *pos = 0;
    if (why && whylen) why[0] = '\0';
    skip_space(&p);
    if (p.i >= p.len) {
        fail(&p, 0, "empty expression");
        *pos = p.pos;
        return -1;
    }
    if (parse_prec(&p, 0) == 0) {
        skip_space(&p);
        if (p.i < p.len) {
            if (p.s[p.i] == ')') fail(&p, p.i, "unbalanced parentheses: ')' without '('");
            else fail(&p, p.i, "unexpected '%c' after a complete expression", p.s[p.i]);
        }
    }
    if (!p.pos)
        for (i = 0; i < p.n; i++) {
            sp += 1 - nargs(p.code[i]);
            if (sp > deepest) deepest = sp;
        }
    if (!p.pos && deepest > STANCE_EXPR_STACK)
        fail(&p, 0, "needs an evaluation stack deeper than %d", STANCE_EXPR_STACK);
    *pos = p.pos;
    if (p.pos) return -1;
    *n = p.n;
    return 0;
}
