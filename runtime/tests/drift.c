/* drift.c - float odometry over one hour: 1 rad/s and V_F = 0.2 m/s (a circle of radius
 * 0.2 m) in 10 ms steps, 360,000 calls of ss_pose_step, against the closed form in double
 * of the same float inputs (theta = yaw_rate dt in float, held: yaw_N = N theta, the COG
 * on the circle x = R sin(yaw), y = R (1 - cos yaw), R = V_F dt / theta' with the exact
 * chord of each arc). Prints the heading and position errors and fails if the heading error
 * exceeds 1e-4 rad (issue 22: "within 1e-4 rad per hour at 1 rad/s in 10 ms steps").
 * Usage: drift [SECONDS]   (default 3600) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "skidsteer.h"

int main(int argc, char **argv)
{
    double seconds = argc > 1 ? atof(argv[1]) : 3600.0;
    ss_pose p = {0, 0, 0, 0};
    ss_twist tw;
    ss_real dt = (ss_real)0.01;
    long n = (long)(seconds / 0.01 + 0.5), k, bad = 0;
    double theta, yaw, R, x, y, e_yaw, e_pos, worst_yaw = 0, worst_pos = 0;
    tw.V_F = (ss_real)0.2, tw.V_S = 0, tw.yaw_rate = 1;
    theta = (double)(tw.yaw_rate * dt); /* the float product the runtime forms */
    R = (double)tw.V_F * (double)dt / theta;
    for (k = 1; k <= n; k++) {
        if (ss_pose_step(&p, &tw, dt) != SS_OK)
            bad++;
        if (k % 1000 == 0 || k == n) {
            yaw = fmod((double)k * theta, 6.283185307179586);
            x = R * sin((double)k * theta);
            y = R * (1 - cos((double)k * theta));
            e_yaw = remainder((double)p.yaw - yaw, 6.283185307179586);
            e_pos = hypot((double)p.x - x, (double)p.y - y);
            if (fabs(e_yaw) > worst_yaw) worst_yaw = fabs(e_yaw);
            if (e_pos > worst_pos) worst_pos = e_pos;
        }
    }
    printf("%s odometry, %.0f s at 1 rad/s in 10 ms steps (%ld steps): heading error at "
           "most %.3g rad, position error at most %.3g m (circle of 0.2 m)\n",
           sizeof(ss_real) == 4 ? "float" : "double", seconds, n, worst_yaw, worst_pos);
    if (bad != 0 || worst_yaw > 1e-4) {
        printf("FAIL (limit 1e-4 rad; %ld failed steps)\n", bad);
        return 1;
    }
    printf("ok\n");
    return 0;
}
