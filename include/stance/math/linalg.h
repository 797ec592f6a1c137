/* stance — small dense linear algebra on row-major n x n matrices in caller memory:
 * the symmetric eigendecomposition (CMA-ES's covariance, the balance QP's
 * pseudo-inverse), LU with partial pivoting (the implicit integrator's W = M - g D -
 * g^2 K) and Cholesky (a joint's S^T IA S in the articulated-body algorithm).
 * Pure functions: no allocation, no state, safe from any thread. */
#ifndef STANCE_MATH_LINALG_H
#define STANCE_MATH_LINALG_H

#ifdef __cplusplus
extern "C" {
#endif

/* Symmetric eigendecomposition A = V diag(ev) V^T of the n x n matrix A (only its upper
 * triangle is read; A is not modified) by Householder reduction to tridiagonal form and
 * implicit QR steps with Wilkinson shifts (Givens bulge chasing). Eigenvalues
 * ascending, V's columns orthonormal. work: n x n + 3 n doubles. Returns 0, or -1 if
 * n < 1, the iteration did not converge in 50 n sweeps or an eigenvalue is not finite
 * (V, ev then undefined). */
int stance_eigen_sym(int n, const double *A, double *V, double *ev, double *work);

/* LU factorisation with partial pivoting, P A = L U, of the n x n matrix A in place
 * (L unit lower below the diagonal, U on and above it; piv[k]: the row swapped with row
 * k at step k). Returns 0, or 1 if a pivot is not above 1e-14 times the largest |A_ij|
 * (singular; A then partly factored). */
int  stance_lu_factor(int n, double *A, int *piv);

/* x <- A^-1 x with the factors of stance_lu_factor */
void stance_lu_solve(int n, const double *LU, const int *piv, double *x);

/* Cholesky factorisation A = L L^T of the symmetric positive definite n x n matrix A
 * (its lower triangle is read): L's lower triangle is written, its upper triangle left
 * alone. Returns 0, or -1 if a pivot is not above 1e-12 times the largest diagonal entry
 * (not positive definite, or rank lost). */
int  stance_cholesky_factor(int n, const double *A, double *L);

/* x = A^-1 b with the factor L of stance_cholesky_factor (x and b may not overlap) */
void stance_cholesky_solve(int n, const double *L, const double *b, double *x);

/* Ainv = A^-1 (n x n) with the factor L of stance_cholesky_factor, column by column */
void stance_cholesky_inverse(int n, const double *L, double *Ainv);

#ifdef __cplusplus
}
#endif

#endif
