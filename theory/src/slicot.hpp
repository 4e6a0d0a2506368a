// Private declarations of the SLICOT 5.0 routines petune calls (libslicot-dev).
//
// Fortran calling convention (gfortran): every argument by pointer, arrays
// column-major (Eigen's default storage), and one hidden `size_t` length per
// CHARACTER argument appended at the end of the list, in order.
#pragma once

#include <cstddef>

extern "C" {

// Solves op(A)ᵀ X + X op(A) = scale·C (DICO = 'C'); X overwrites C.
void sb03md_(const char* dico, const char* job, const char* fact, const char* trana, const int* n,
             double* a, const int* lda, double* u, const int* ldu, double* c, const int* ldc,
             double* scale, double* sep, double* ferr, double* wr, double* wi, int* iwork,
             double* dwork, const int* ldwork, int* info, std::size_t dico_len, std::size_t job_len,
             std::size_t fact_len, std::size_t trana_len);

// Solves op(A)ᵀ X + X op(A) = scale·C for A upper quasi-triangular (real
// Schur form); X overwrites C (symmetric). INFO = 1: A and −A have (nearly)
// common eigenvalues.
void sb03my_(const char* trana, const int* n, const double* a, const int* lda, double* c,
             const int* ldc, double* scale, int* info, std::size_t trana_len);

// Pole placement: F such that A + B F has the eigenvalues WR + j·WI.
void sb01bd_(const char* dico, const int* n, const int* m, const int* np, const double* alpha,
             double* a, const int* lda, const double* b, const int* ldb, double* wr, double* wi,
             int* nfp, int* nap, int* nup, double* f, const int* ldf, double* z, const int* ldz,
             const double* tol, double* dwork, const int* ldwork, int* iwarn, int* info,
             std::size_t dico_len);

// Continuous algebraic Riccati equation Q + AᵀX + XA − (L + XB) R⁻¹ (L + XB)ᵀ = 0.
// Q, R and L are modified internally (restored on exit): pass copies.
void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo,
             const char* jobl, const char* sort, const int* n, const int* m, const int* p,
             const double* a, const int* lda, const double* b, const int* ldb, double* q,
             const int* ldq, double* r, const int* ldr, double* l, const int* ldl, double* rcond,
             double* x, const int* ldx, double* alfar, double* alfai, double* beta, double* s,
             const int* lds, double* t, const int* ldt, double* u, const int* ldu,
             const double* tol, int* iwork, double* dwork, const int* ldwork, int* bwork, int* info,
             std::size_t dico_len, std::size_t jobb_len, std::size_t fact_len, std::size_t uplo_len,
             std::size_t jobl_len, std::size_t sort_len);

// LAPACK: solves op(A) X + isgn X op(B) = scale·C for A, B upper
// quasi-triangular (real Schur form); X overwrites C. INFO = 1: A and −isgn B
// have (nearly) common eigenvalues (perturbed values used).
void dtrsyl_(const char* trana, const char* tranb, const int* isgn, const int* m, const int* n,
             const double* a, const int* lda, const double* b, const int* ldb, double* c,
             const int* ldc, double* scale, int* info, std::size_t trana_len,
             std::size_t tranb_len);

// LAPACK: real Schur form A = Z T Zᵀ (JOBVS = 'V': Z too), eigenvalues WR + j·WI.
void dgees_(const char* jobvs, const char* sort, int (*select)(const double*, const double*),
            const int* n, double* a, const int* lda, int* sdim, double* wr, double* wi, double* vs,
            const int* ldvs, double* work, const int* lwork, int* bwork, int* info,
            std::size_t jobvs_len, std::size_t sort_len);

}  // extern "C"
