/* odometry.c - dead reckoning from logged wheel speeds with a map from `skidsteer export c`.
 *
 *   skidsteer export c --robot utar -o gen          (writes gen/robot_map.h and the runtime)
 *   cc -std=c99 -O2 -Igen odometry.c gen/skidsteer.c -lm -o odometry
 *   ./odometry wheel_speeds.csv > path.csv
 *
 * Reads a CSV whose first three columns are t (s), v_left, v_right (m/s; further columns are
 * ignored), holds each row's side speeds until the next row (zero-order hold, as
 * skidsteer's kinematic_simulate does), looks up the steady twist in the map and integrates
 * it exactly (an arc per step; yaw wrapped into (-pi, pi]). Writes t,x,y,yaw (m, m, rad; REP 103, start at the origin) to
 * standard output, and a summary to standard error. A row the map cannot answer (outside
 * the grid, NaN) is reported and its step holds the last good twist.
 */
#include <stdio.h>
#include <stdlib.h>

#define ROBOT_MAP_IMPLEMENTATION /* this file holds the map's tables (one per program) */
#include "robot_map.h"
#include "skidsteer.h"

int main(int argc, char **argv)
{
    char line[512];
    FILE *in;
    ss_pose pose = {0, 0, 0, 0};
    ss_twist twist = {0, 0, 0};
    double t_prev = 0;
    long rows = 0, bad = 0;
    int have_prev = 0;

    if (argc != 2) {
        fprintf(stderr, "usage: %s WHEEL_SPEEDS.csv\n", argv[0]);
        return 2;
    }
    in = fopen(argv[1], "r");
    if (in == NULL) {
        perror(argv[1]);
        return 2;
    }
    if (fgets(line, sizeof line, in) == NULL) { /* the header line */
        fprintf(stderr, "%s: empty file\n", argv[1]);
        fclose(in);
        return 2;
    }
    printf("t,x,y,yaw\n");
    while (fgets(line, sizeof line, in) != NULL) {
        char *end;
        double t = strtod(line, &end), vl, vr;
        ss_status st;
        if (*end != ',')
            continue;
        vl = strtod(end + 1, &end);
        if (*end != ',')
            continue;
        vr = strtod(end + 1, &end);
        if (have_prev /* the previous row's twist, held over [t_prev, t] */
            && ss_pose_step(&pose, &twist, (ss_real)(t - t_prev)) != SS_OK) {
            fprintf(stderr, "t = %g s: the pose step failed (dt %g s)\n", t, t - t_prev);
            bad++;
        }
        printf("%.6f,%.9f,%.9f,%.9f\n", t, (double)pose.x, (double)pose.y, (double)pose.yaw);
        st = ss_map_twist(&robot_map, (ss_real)vl, (ss_real)vr, &twist);
        if (st != SS_OK) { /* twist keeps its last good value */
            fprintf(stderr, "t = %g s: %s (v_left %g, v_right %g m/s)\n", t,
                    ss_status_string(st), vl, vr);
            bad++;
        }
        t_prev = t;
        have_prev = 1;
        rows++;
    }
    fclose(in);
    fprintf(stderr, "%s (%s): %ld rows, %ld not in the map; final pose x %.4f m, y %.4f m, "
            "yaw %.4f rad\n", ROBOT_ROBOT_NAME, ROBOT_MAP_REAL, rows, bad, (double)pose.x,
            (double)pose.y, (double)pose.yaw);
    return bad == 0 ? 0 : 1;
}
