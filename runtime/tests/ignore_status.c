/* ignore_status.c - a caller that drops a status: runtime/test.sh compiles it with
 * -Werror and expects the build to FAIL (SS_NODISCARD); with -DUSE_IT (the control) it
 * uses the status and must compile. It also includes the header under -ffast-math, which
 * callers may use (only the implementation refuses it). */
#include "skidsteer.h"

int caller(ss_pose *p, const ss_twist *t);
int caller(ss_pose *p, const ss_twist *t)
{
#ifdef USE_IT
    return ss_pose_step(p, t, (ss_real)0.01) == SS_OK;
#else
    ss_pose_step(p, t, (ss_real)0.01);
    return 1;
#endif
}
