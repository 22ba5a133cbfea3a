"""Checks agripath's mission exports with real consumers.

Usage: check_exports.py WPL PLAN KML GEOJSON WAYPOINTS

- the WPL file loads in pymavlink's MAVWPLoader (what MAVProxy and many tools use) with home,
  a takeoff, the planned ground speed (DO_CHANGE_SPEED, speed type 1), WAYPOINTS
  NAV_WAYPOINT items with the yaw unset (NaN, not 0 = north) and a landing at the goal,
  every positioned item in one MAVLink frame;
- the .plan file carries every key QGroundControl's plan loader requires;
- the KML parses as XML in the KML 2.2 namespace with an absolute-altitude LineString;
- the GeoJSON is an RFC 7946 FeatureCollection with [longitude, latitude] positions.
Prints 'N passed, M failed' and exits non-zero on any failure.
"""

import json
import math
import sys
import xml.etree.ElementTree as ET

from pymavlink import mavutil, mavwp

from tally import check, finish


wpl, plan, kml, geojson, count = sys.argv[1:6]
count = int(count)

loader = mavwp.MAVWPLoader()
n = loader.load(wpl)
L = mavutil.mavlink
items = [loader.wp(i) for i in range(1, loader.count())]
speeds = [w for w in items if w.command == L.MAV_CMD_DO_CHANGE_SPEED]
check(n == count + 3 + len(speeds), f"pymavlink loaded {n} items, expected {count + 3 + len(speeds)} (home, takeoff, speeds, waypoints, land)")
# One leg flown at one speed: a single ground-speed item, before the first waypoint.
check(len(speeds) == 1 and items[1].command == L.MAV_CMD_DO_CHANGE_SPEED, f"speed items {[(w.seq, w.param2) for w in speeds]}")
check(all(w.param1 == 1 and w.param2 > 0 and w.param3 == -1 for w in speeds), f"ground speeds {[(w.param1, w.param2, w.param3) for w in speeds]}")
items = [w for w in items if w.command != L.MAV_CMD_DO_CHANGE_SPEED]
frames = {w.frame for w in items}
check(len(frames) == 1, f"one altitude frame expected, got {frames}")
check(items[0].command == L.MAV_CMD_NAV_TAKEOFF, f"first item {items[0].command}, want a takeoff")
check(items[-1].command == L.MAV_CMD_NAV_LAND, f"last item {items[-1].command}, want a landing at the goal")
commands = {w.command for w in items[1:-1]}
check(commands == {L.MAV_CMD_NAV_WAYPOINT}, f"commands {commands}")
check(all(math.isnan(w.param4) for w in items[1:-1]), f"yaw left unset: {[w.param4 for w in items[1:-1]][:5]}")
check(all(-90 <= loader.wp(i).x <= 90 and -180 <= loader.wp(i).y <= 180 for i in range(loader.count())), "lat/lon ranges")

p = json.load(open(plan))
for key in ["fileType", "version", "groundStation", "mission", "geoFence", "rallyPoints"]:
    check(key in p, f".plan lacks {key}")
check(p.get("fileType") == "Plan" and p.get("version") == 1, "fileType Plan, version 1")
m = p["mission"]
for key in ["version", "firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed", "plannedHomePosition", "items"]:
    check(key in m, f"mission lacks {key}")
check(m.get("version") == 2, "mission version 2")
# The file's speeds are the plan's (the scenario's cruise speed), not a tool's default.
check(m.get("cruiseSpeed") == m.get("hoverSpeed") == speeds[0].param2 if speeds else False, f"cruise {m.get('cruiseSpeed')}, hover {m.get('hoverSpeed')}")
for item in m["items"]:
    for key in ["type", "command", "frame", "params", "autoContinue", "doJumpId"]:
        check(key in item, f"item lacks {key}")
    check(item["type"] == "SimpleItem" and len(item["params"]) == 7, "SimpleItem with 7 params")
check([i["doJumpId"] for i in m["items"]] == list(range(1, len(m["items"]) + 1)), "doJumpId sequence")
for c in p["geoFence"]["circles"]:
    check(c["inclusion"] is False and "center" in c["circle"] and "radius" in c["circle"], "exclusion circle")
check("points" in p["rallyPoints"], "rally points")

root = ET.parse(kml).getroot()
ns = "{http://www.opengis.net/kml/2.2}"
check(root.tag == ns + "kml", f"KML root {root.tag}")
line = root.find(f".//{ns}LineString")
check(line is not None and line.find(f"{ns}altitudeMode").text == "absolute", "absolute LineString")
coords = line.find(f"{ns}coordinates").text.split()
check(len(coords) == count, f"{len(coords)} KML coordinates, expected {count}")

g = json.load(open(geojson))
check(g.get("type") == "FeatureCollection", "FeatureCollection")
path = g["features"][0]
check(path["type"] == "Feature" and path["geometry"]["type"] == "LineString", "LineString feature")
pos = path["geometry"]["coordinates"]
check(len(pos) == count and all(-180 <= q[0] <= 180 and -90 <= q[1] <= 90 for q in pos), "lon, lat order")
check(abs(pos[0][0] - loader.wp(1).y) < 1e-7 and abs(pos[0][1] - loader.wp(1).x) < 1e-7, "GeoJSON and WPL agree")
for f in g["features"][1:]:
    ring = f["geometry"]["coordinates"][0]
    check(f["geometry"]["type"] == "Polygon" and ring[0] == ring[-1], "closed keep-out ring")

finish("exports")
