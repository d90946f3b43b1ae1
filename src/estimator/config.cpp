#include "sinsalign/estimator/config.hpp"

#include <cmath>
#include <cstddef>

namespace sinsalign {

int Timing::ratio() const { return static_cast<int>(std::lround(step_period_s / sample_period_s)); }
long Timing::ticks_t1() const { return std::lround(duration_s / sample_period_s); }
long Timing::ticks_t() const { return std::lround(duration_s / step_period_s); }

ResolvedTimeLine resolve_time_line(const ObserverDesign& o, const Timing& t) {
    ResolvedTimeLine r;
    const double default_start = r.start_s;
    const bool short_run =
        !o.start_s && std::isfinite(t.average_from_s) && t.average_from_s < 2.5 * default_start;
    r.start_s = o.start_s ? *o.start_s : (short_run ? 0.4 * t.average_from_s : default_start);
    r.coarse_from_s = o.coarse_from_s ? *o.coarse_from_s : (short_run ? r.start_s / 30.0 : 2.0);
    r.filter_start_s = o.filter_start_s ? *o.filter_start_s : (short_run ? r.start_s / 30.0 : 2.0);
    return r;
}

long step_at(double t_s, double step_period_s) {
    return std::lround(std::ceil(t_s / step_period_s - 1e-9));
}

int ImuAxes::determinant() const {
    int m[3][3] = {};
    for (int i = 0; i < 3; ++i) {
        if (axis[static_cast<std::size_t>(i)] < 0 || axis[static_cast<std::size_t>(i)] > 2)
            return 0;
        m[i][axis[static_cast<std::size_t>(i)]] = sign[static_cast<std::size_t>(i)] < 0 ? -1 : 1;
    }
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

}  // namespace sinsalign
