/* skidsteer.c - the implementation of the skidsteer C runtime (skidsteer.h, stb style). */
#define SKIDSTEER_IMPLEMENTATION
#include "skidsteer.h"
