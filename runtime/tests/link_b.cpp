// link_b.cpp - the second translation unit of the link_a.c program: it includes the map
// header without ROBOT_MAP_IMPLEMENTATION (a declaration only) and the C++ wrapper, and
// checks that it sees the same robot_map as link_a.c (one copy per program).
#include <cstdio>

#include "robot_map.h"
#include "skidsteer.hpp"

extern "C" int link_a_status(void);

int main() {
  skidsteer::Map m(robot_map);
  auto t = m.twist(static_cast<skidsteer::real>(0.1), static_cast<skidsteer::real>(0.2));
  const bool ok = t.ok() && link_a_status() == 0 && m.check() == skidsteer::Status::ok &&
                  robot_map.n_points == ROBOT_MAP_N_POINTS;
  std::printf("%s: robot_map (%ld points) shared by a C and a C++ translation unit\n",
              ok ? "ok" : "FAILED", robot_map.n_points);
  return ok ? 0 : 1;
}
