// The body of the lock-step 1 kHz kernel with AVX2 intrinsics (4 doubles per register), included
// by montecarlo_batch.cpp once per instruction set (SINSALIGN_KERNEL_NAME,
// SINSALIGN_KERNEL_TARGET). Element chunks of 4 in the outer loop, the ticks of a block in the
// inner one, so the filter's state stays in registers. Every operation is the scalar path's (+ − ×
// ÷ floor, same order, no FMA: intrinsics of separate multiply and add, and -ffp-contract=off).
__attribute__((target(SINSALIGN_KERNEL_TARGET))) void SINSALIGN_KERNEL_NAME(
    LaneState& L, const Sec* sec, int nsec, const double* t, const double* omc, const double* s,
    int count) {
    const __m256d two = _mm256_set1_pd(2.0), one = _mm256_set1_pd(1.0);
    const __m256d scale = _mm256_set1_pd(0x1p-49), tiny = _mm256_set1_pd(0x1p-1000);
    const __m256d sign = _mm256_set1_pd(-0.0);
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
            const __m256d q = _mm256_mul_pd(x, rinv);
            __m256d k = _mm256_floor_pd(q);
            const __m256d f = _mm256_sub_pd(q, k);
            const __m256d m = _mm256_add_pd(_mm256_mul_pd(_mm256_andnot_pd(sign, q), scale), tiny);
            const __m256d ok = _mm256_and_pd(_mm256_cmp_pd(f, m, _CMP_GT_OQ),
                                             _mm256_cmp_pd(f, _mm256_sub_pd(one, m), _CMP_LT_OQ));
            if (_mm256_movemask_pd(ok) != 0xF)
                k = _mm256_floor_pd(_mm256_div_pd(x, _mm256_load_pd(L.weight + b)));
            __m256d in = _mm256_mul_pd(k, nom);
            // the filter (6): one or two sections (checked by the caller)
            {
                __m256d n = in;  // N(x) of the section's zeros (IirFilter::step)
                if (za == 2)
                    n = _mm256_add_pd(_mm256_add_pd(in, ax2), _mm256_mul_pd(two, ax1));
                else if (za == 1)
                    n = _mm256_add_pd(in, ax1);
                const __m256d r =
                    _mm256_sub_pd(_mm256_sub_pd(_mm256_mul_pd(g0, n), _mm256_mul_pd(c0, ay1)),
                                  _mm256_mul_pd(e0, ady1));
                const __m256d dy = _mm256_add_pd(ady1, r);
                const __m256d y = _mm256_add_pd(ay1, dy);
                ax2 = ax1;
                ax1 = in;
                ady1 = dy;
                ay1 = y;
                in = y;
            }
            if (nsec == 2) {
                __m256d n = in;
                if (zb == 2)
                    n = _mm256_add_pd(_mm256_add_pd(in, bx2), _mm256_mul_pd(two, bx1));
                else if (zb == 1)
                    n = _mm256_add_pd(in, bx1);
                const __m256d r =
                    _mm256_sub_pd(_mm256_sub_pd(_mm256_mul_pd(g1, n), _mm256_mul_pd(c1, by1)),
                                  _mm256_mul_pd(e1, bdy1));
                const __m256d dy = _mm256_add_pd(bdy1, r);
                const __m256d y = _mm256_add_pd(by1, dy);
                bx2 = bx1;
                bx1 = in;
                bdy1 = dy;
                by1 = y;
                in = y;
            }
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
