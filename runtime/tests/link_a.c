/* link_a.c - with link_b.cpp: a program of two translation units that both include the
 * generated map header and the runtime (runtime/test.sh, "one copy per program"). This C
 * file holds the map's tables (ROBOT_MAP_IMPLEMENTATION) and the runtime
 * (SKIDSTEER_IMPLEMENTATION); the C++ file uses both through their declarations. */
#define SKIDSTEER_IMPLEMENTATION
#include "skidsteer.h"
#define ROBOT_MAP_IMPLEMENTATION
#include "robot_map.h"

int link_a_status(void);
int link_a_status(void)
{
    ss_twist t;
    return (int)ss_map_twist(&robot_map, (ss_real)0.1, (ss_real)0.2, &t);
}
