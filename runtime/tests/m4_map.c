/* m4_map.c - the U.T.A.R. map (utar_map.h from skidsteer export c) in its own translation
 * unit, for the Cortex-M4F size report of runtime/test.sh. */
#define UTAR_MAP_IMPLEMENTATION /* the one file that holds the tables */
#include "utar_map.h"
