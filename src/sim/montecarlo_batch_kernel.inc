// The body of the lock-step 1 kHz kernel with AVX2 intrinsics (4 doubles per register), included
// by montecarlo_batch.cpp once per instruction set (SINSALIGN_KERNEL_NAME,
// SINSALIGN_KERNEL_TARGET). Element chunks of 4 in the outer loop, the ticks of a block in the
// inner one, so the filter's state stays in registers. Every operation is the scalar path's (+ − ×
// ÷ floor, same order, no FMA: intrinsics of separate multiply and add, and -ffp-contract=off).
__attribute__((target(SINSALIGN_KERNEL_TARGET))) void SINSALIGN_KERNEL_NAME(
    LaneState& L, const Sec* sec, int nsec, const double* t, const double* omc, const double* s,
    int count) {
    const __m256d g0 = _mm256_set1_pd(sec[0].g), c0 = _mm256_set1_pd(sec[0].c),
                  e0 = _mm256_set1_pd(sec[0].e);
    const __m256d g1 = _mm256_set1_pd(sec[1].g), c1 = _mm256_set1_pd(sec[1].c),
                  e1 = _mm256_set1_pd(sec[1].e);
    const int za = sec[0].zeros, zb = sec[1].zeros;
    for (int b = 0; b < kN; b += 4) {
        const __m256d rate = _mm256_load_pd(L.rate + b), ac = _mm256_load_pd(L.amp_cos + b),
                      as = _mm256_load_pd(L.amp_sin + b), rinv = _mm256_load_pd(L.rinv + b),
                      nom = _mm256_load_pd(L.nominal + b);
        __m256d ax1 = _mm256_load_pd(L.x1[0] + b), ax2 = _mm256_load_pd(L.x2[0] + b),
                ay1 = _mm256_load_pd(L.y1[0] + b), ady1 = _mm256_load_pd(L.dy1[0] + b);
        __m256d bx1 = _mm256_load_pd(L.x1[1] + b), bx2 = _mm256_load_pd(L.x2[1] + b),
                by1 = _mm256_load_pd(L.y1[1] + b), bdy1 = _mm256_load_pd(L.dy1[1] + b);
        __m256d out = _mm256_setzero_pd();
        for (int j = 0; j < count; ++j) {
            // the closed form: (rate·t + amp_cos·(1 − c)) + amp_sin·s
            const __m256d x =
                _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(rate, _mm256_set1_pd(t[j])),
                                            _mm256_mul_pd(ac, _mm256_set1_pd(omc[j]))),
                              _mm256_mul_pd(as, _mm256_set1_pd(s[j])));
            // the count floor(x / w), by the checked reciprocal (count_fast)
            __m256d in = count_avx2(x, rinv, nom, L.weight + b);
            // the filter (6): one or two sections (checked by the caller)
            in = section_avx2(in, za, g0, c0, e0, ax1, ax2, ay1, ady1);
            if (nsec == 2) in = section_avx2(in, zb, g1, c1, e1, bx1, bx2, by1, bdy1);
            out = in;
        }
        _mm256_store_pd(L.x1[0] + b, ax1);
        _mm256_store_pd(L.x2[0] + b, ax2);
        _mm256_store_pd(L.y1[0] + b, ay1);
        _mm256_store_pd(L.dy1[0] + b, ady1);
        _mm256_store_pd(L.x1[1] + b, bx1);
        _mm256_store_pd(L.x2[1] + b, bx2);
        _mm256_store_pd(L.y1[1] + b, by1);
        _mm256_store_pd(L.dy1[1] + b, bdy1);
        _mm256_store_pd(L.y + b, out);
    }
}
