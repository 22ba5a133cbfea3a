"""Checks that a mission's loiter times reach pymavlink as holds.

Usage: check_holds.py MULTIROTOR_WPL FIXED_WING_WPL SECONDS...

In the multirotor file every item between the takeoff and the return-to-launch but the
planned ground speeds (DO_CHANGE_SPEED) is a NAV_WAYPOINT and the non-zero hold times (param 1) are exactly SECONDS; in the fixed-wing file
the same times are NAV_LOITER_TIME items (param 1) and every other item is a NAV_WAYPOINT.
Prints 'holds: N passed, M failed'.
"""

import sys

from pymavlink import mavutil, mavwp

from tally import check, finish

L = mavutil.mavlink

multi, fixed = sys.argv[1:3]
want = sorted(float(s) for s in sys.argv[3:])
for path, hold_cmd in [(multi, L.MAV_CMD_NAV_WAYPOINT), (fixed, L.MAV_CMD_NAV_LOITER_TIME)]:
    loader = mavwp.MAVWPLoader()
    n = loader.load(path)
    items = [loader.wp(i) for i in range(1, n)]
    check(items[0].command == L.MAV_CMD_NAV_TAKEOFF, f"{path}: first item {items[0].command}")
    check(items[-1].command == L.MAV_CMD_NAV_RETURN_TO_LAUNCH, f"{path}: last item {items[-1].command}")
    # The planned ground speed (DO_CHANGE_SPEED, speed type 1 in param 1) is not a hold.
    speeds = [w for w in items if w.command == L.MAV_CMD_DO_CHANGE_SPEED]
    check(speeds and all(w.param1 == 1 and w.param2 > 0 for w in speeds), f"{path}: speed items {[(w.param1, w.param2) for w in speeds]}")
    items = [w for w in items[1:-1] if w.command != L.MAV_CMD_DO_CHANGE_SPEED]
    held = [w for w in items if w.param1 > 0]
    check(sorted(w.param1 for w in held) == want, f"{path}: holds {[w.param1 for w in held]}, want {want}")
    check(all(w.command == hold_cmd for w in held), f"{path}: hold commands {[w.command for w in held]}")
    rest = {w.command for w in items if w.param1 == 0}
    check(rest == {L.MAV_CMD_NAV_WAYPOINT}, f"{path}: other commands {rest}")

finish("holds")
