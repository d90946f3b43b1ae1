#include "sinsalign/config.hpp"

#include <cmath>

namespace sinsalign {

int Timing::ratio() const { return static_cast<int>(std::lround(t_s / t1_s)); }
long Timing::ticks_t1() const { return std::lround(duration_s / t1_s); }
long Timing::ticks_t() const { return std::lround(duration_s / t_s); }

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

long step_at(double t_s, double step_s) { return std::lround(std::ceil(t_s / step_s - 1e-9)); }

}  // namespace sinsalign
