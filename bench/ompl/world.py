"""Writes the world file of bench/ompl/peer.cpp from an agripath scenario.

    python3 world.py SCENARIO_JSON ERROR_BOUND_M > WORLD

SCENARIO_JSON is `agripath scenario show SCENARIO --format json` (every default filled
in); ERROR_BOUND_M is the plan's `terrain_error_bound_m` (agripath's height-field error
bound). Only analytic terrain (Gaussian mountains over a base) and keep-out cylinders are
written: a scenario with an elevation model or scanned obstacles is refused, since the peer
does not model them.
"""

import json
import sys


def main():
    s = json.load(open(sys.argv[1]))
    e = float(sys.argv[2])
    t = s["terrain"]
    if t.get("dem") or s.get("obstacles"):
        sys.exit(f"{sys.argv[1]}: the OMPL peer models analytic terrain and cylinders only")
    u, sp = s["uav"], s["space"]
    out = [
        "box {} {} {} {} {} {}".format(*sp["x"], *sp["y"], *sp["z"]),
        "start {} {} {}".format(*s["start"]["position"]),
        "goal {} {} {}".format(*s["goal"]["position"]),
        f"base {t.get('base_m', 0.0)}",
        f"min_agl {u['min_agl_m']}",
        f"max_alt {u['max_alt_m']}",
        f"pitch_deg {u['max_pitch_deg']}",
        f"max_path {u['max_path_m']}",
        f"spacing {s['planner']['sample_spacing_m']}",
        f"error_bound {e!r}",
    ]
    if u.get("max_agl_m") is not None:
        out.append(f"max_agl {u['max_agl_m']}")
    for m in t.get("mountains", []):
        out.append("mountain {} {} {} {} {}".format(*m["center"], m["height_m"], *m["spread_m"]))
    for c in s.get("threats", {}).get("cylinders", []):
        top = c.get("top_m")
        out.append("cylinder {} {} {} {}".format(*c["center"], c["radius_m"], "inf" if top is None else top))
    print("\n".join(out))


if __name__ == "__main__":
    main()
