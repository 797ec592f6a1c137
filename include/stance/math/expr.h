/* stance — arithmetic expressions of a few named variables, in the syntax of the Lepton
 * library that OpenSim's ExpressionBasedBushingForce uses for its Mx ... Fz strings.
 *
 * An expression is compiled once into a flat postfix program (an instruction code and a
 * number per instruction, in the caller's arrays) and evaluated on a fixed-size stack:
 * no allocation, safe from any thread.
 *
 * Syntax (Lepton's):
 *   numbers      123  1.5  .5  2e-3  1.5E+4  (no sign: a leading - is the operator)
 *   variables    the names the caller passes (e.g. theta_x ... delta_z)
 *   operators    + - * / ^ and unary -; precedence, lowest first: + -, then * /, then
 *                unary -, then ^; + - * / associate to the left, ^ to the right, so
 *                -x^2 = -(x^2), 2^3^2 = 2^9, 2^-1*4 = (2^-1)*4, -a*b = (-a)*b
 *   parentheses  ( )
 *   functions    sqrt exp log sin cos sec csc tan cot asin acos atan sinh cosh tanh
 *                erf erfc step delta square cube recip abs (one argument) and min max
 *                (two); step(x) = 1 if x >= 0 else 0, delta(x) = 1 if x == 0 else 0,
 *                recip(x) = 1/x, sec = 1/cos, csc = 1/sin, cot = 1/tan
 *   white space  between tokens, ignored
 * Evaluation as Lepton's optimised program: every subexpression of constants is folded
 * to its value when compiled, and x^C for a constant C that is an integer is repeated
 * multiplication by squaring (1/x first when C < 0), x^0.5 is sqrt(x), any other x^y is
 * pow(x, y). */
#ifndef STANCE_EXPR_H
#define STANCE_EXPR_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_EXPR_STACK 32    /* the deepest evaluation stack a program may need */
#define STANCE_EXPR_NEST  32    /* the deepest nesting of parentheses and operands */

/* Compile text (its first len bytes, or up to its NUL if len < 0) with variables
 * var[0..nvar) into code[0..*n) and val[0..*n) (at most cap instructions). Returns 0,
 * or -1 with *pos the 1-based character of text where it is wrong and the reason in
 * why ("unknown variable 'x' (expected theta_x, ...)", "unbalanced parentheses", ...). */
int stance_expr_compile(const char *text, int len, const char *const *var, int nvar,
                        int *code, double *val, int cap, int *n, int *pos, char *why,
                        size_t whylen);

/* the value of the program code/val[0..n) at the variables' values x[0..nvar) */
double stance_expr_eval(const int *code, const double *val, int n, const double *x);

#ifdef __cplusplus
}
#endif

#endif
