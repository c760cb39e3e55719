/*
 * The bare arithmetic of the FMU steps: dense matrix-vector products as straightforward C
 * loops (no BLAS). bench/run.py compiles this file several times with different flags, each
 * time with another SUFFIX, and links all variants into fmu_bench:
 *   _o2      gcc -O2                (the reference: plain C loops at -O2)
 *   _o3      gcc -O3                (auto-vectorized, baseline x86-64 = SSE2, the ISA the
 *                                    FMUs are compiled for)
 *   _native  gcc -O3 -march=native  (auto-vectorized for this CPU: AVX2/AVX-512, FMA)
 * Two loop orders of the same product y (+)= M x:
 *   dot   y_i = sum_j M_ij x_j over a row-major M: one sequential reduction per row, which
 *         gcc does not vectorize without -ffast-math;
 *   axpy  y += x_j M[:,j] over a column-major M (what nalgebra's gemv does): vectorizable.
 */
#include <stddef.h>
#define CAT2(a, b) a##b
#define CAT(a, b) CAT2(a, b)

void CAT(mv_dot, SUFFIX)(int r, int c, const double *restrict M, const double *restrict x,
                         double *restrict y, int acc) {
    for (int i = 0; i < r; i++) {
        double s = acc ? y[i] : 0.0;
        const double *row = M + (size_t)i * c;
        for (int j = 0; j < c; j++) s += row[j] * x[j];
        y[i] = s;
    }
}

void CAT(mv_axpy, SUFFIX)(int r, int c, const double *restrict Mt, const double *restrict x,
                          double *restrict y, int acc) {
    if (!acc)
        for (int i = 0; i < r; i++) y[i] = 0.0;
    for (int j = 0; j < c; j++) {
        double xj = x[j];
        const double *col = Mt + (size_t)j * r;
        for (int i = 0; i < r; i++) y[i] += xj * col[i];
    }
}
