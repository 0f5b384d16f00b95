/* m4_main.c - a minimal firmware main for the Cortex-M4F build (runtime/test.sh): the
 * runtime and the U.T.A.R. map, one call of each function on inputs the compiler cannot
 * see, results kept in volatile sinks so that nothing is optimised away. The map is in its
 * own translation unit (m4_map.c) so that arm-none-eabi-size reports code and tables apart. */
#include "skidsteer.h"
#include "utar_map.h" /* the declaration of utar_map; m4_map.c holds its tables */

static const ss_map *const m4_map = &utar_map;

volatile ss_real m4_in[4] = {(ss_real)0.1, (ss_real)0.2, (ss_real)0.3, (ss_real)0.2};
volatile ss_real m4_out[8];
volatile int m4_status;

int main(void)
{
    ss_twist t = {0, 0, 0};
    ss_pose p = {0, 0, 0, 0};
    ss_real l = 0, r = 0;
    int s = 0;
    s |= (int)ss_map_twist(m4_map, m4_in[0], m4_in[1], &t);
    s |= (int)ss_pose_step(&p, &t, (ss_real)0.01);
    s |= (int)ss_map_inverse(m4_map, m4_in[2], m4_in[3], &l, &r);
    m4_out[0] = p.x, m4_out[1] = p.y, m4_out[2] = p.yaw, m4_out[3] = l, m4_out[4] = r;
    s |= (int)ss_equivalent_twist((ss_real)0.8, 1, m4_in[0], m4_in[1], &t);
    s |= (int)ss_equivalent_inverse((ss_real)0.8, 1, m4_in[2], m4_in[3], &l, &r);
    m4_out[5] = t.yaw_rate, m4_out[6] = l, m4_out[7] = r;
    s |= (int)ss_map_check(m4_map);
    m4_status = s + (ss_status_string((ss_status)s)[0] != 0);
    return 0;
}
