"""Every exported .plan through MAVSDK (v4: its C++ core in this process) to a simulated vehicle.

Usage: check_mavsdk.py PLAN...

For each file: MAVSDK's own QGroundControl plan parser imports it
(`MissionRaw.import_qgroundcontrol_mission`) and MAVSDK's mission protocol uploads the items
to a small vehicle written here with pymavlink: it sends heartbeats (ArduPilot or PX4, as the
file's firmwareType says), answers MISSION_COUNT with MISSION_REQUEST_INT for every item,
records each MISSION_ITEM_INT and acknowledges. The check: the vehicle holds exactly the
file's items (commands, frames, the seven parameters with unset ones NaN, positions to 1e-7
degrees, altitudes), the upload succeeds, and sprayer items sit where the file has them.
Prints 'mavsdk: N passed, M failed'.
"""

import json
import math
import socket
import sys
import threading
import time

from pymavlink import mavutil

from mavsdk import Configuration, ComponentType, Mavsdk
from mavsdk.plugins.mission_raw import MissionRaw

from tally import check, finish

L = mavutil.mavlink


class Vehicle(threading.Thread):
    """A MAVLink vehicle that speaks the mission upload protocol and records the items."""

    def __init__(self, port, autopilot):
        super().__init__(daemon=True)
        self.link = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=1, source_component=1)
        self.autopilot = autopilot
        self.items = {}
        self.count = None
        self.peer = (0, 0)
        self.seen = set()
        self.done = threading.Event()
        self.stop = False

    def run(self):
        last_beat = 0.0
        while not self.stop:
            now = time.time()
            if now - last_beat > 0.5:
                self.link.mav.heartbeat_send(L.MAV_TYPE_QUADROTOR, self.autopilot, 0, 0, L.MAV_STATE_STANDBY)
                last_beat = now
            msg = self.link.recv_match(blocking=True, timeout=0.05)
            if msg is None:
                continue
            kind = msg.get_type()
            self.seen.add(kind)
            if kind == "MISSION_COUNT" and msg.mission_type == L.MAV_MISSION_TYPE_MISSION:
                self.count = msg.count
                self.items = {}
                self.peer = (msg.get_srcSystem(), msg.get_srcComponent())
                self.request(0)
            elif kind in ("MISSION_ITEM_INT", "MISSION_ITEM") and self.count is not None:
                self.items[msg.seq] = msg
                if len(self.items) < self.count:
                    self.request(msg.seq + 1)
                else:
                    self.link.mav.mission_ack_send(msg.get_srcSystem(), msg.get_srcComponent(), L.MAV_MISSION_ACCEPTED, L.MAV_MISSION_TYPE_MISSION)
                    self.done.set()

    def request(self, seq):
        self.link.mav.mission_request_int_send(*self.peer, seq, L.MAV_MISSION_TYPE_MISSION)


def same(a, b):
    return (math.isnan(a) and math.isnan(b)) or abs(a - b) <= 1e-4 * max(1.0, abs(b))


def free_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def check_file(path):
    plan = json.load(open(path))
    want = plan["mission"]["items"]
    autopilot = {3: L.MAV_AUTOPILOT_ARDUPILOTMEGA, 12: L.MAV_AUTOPILOT_PX4}[plan["mission"]["firmwareType"]]
    port = free_port()
    mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    mavsdk.add_any_connection(f"udpin://127.0.0.1:{port}")
    vehicle = Vehicle(port, autopilot)
    vehicle.start()
    try:
        system = mavsdk.first_autopilot(10.0)
        check(system is not None, f"{path}: MAVSDK found no vehicle")
        if system is None:
            return
        mission = MissionRaw(system)
        imported = mission.import_qgroundcontrol_mission(path)
        items = imported.mission_items
        # MAVSDK puts the planned home first for ArduPilot, which counts home as item 0.
        offset = 1 if autopilot == L.MAV_AUTOPILOT_ARDUPILOTMEGA and len(items) == len(want) + 1 else 0
        check(len(items) == len(want) + offset, f"{path}: MAVSDK imported {len(items)} items, the file has {len(want)}")
        mission.upload_mission(items)
        check(vehicle.done.wait(10.0), f"{path}: the upload did not finish")
        got = [vehicle.items[k] for k in sorted(vehicle.items)]
        check(len(got) == len(items), f"{path}: the vehicle holds {len(got)} items, MAVSDK sent {len(items)}")
        for k, (w, g) in enumerate(zip(want, got[offset:])):
            where = f"{path}: item {k + 1}"
            check(g.command == w["command"], f"{where}: command {g.command}, want {w['command']}")
            check(g.frame == w["frame"], f"{where}: frame {g.frame}, want {w['frame']}")
            p = [math.nan if v is None else v for v in w["params"]]
            for i, v in enumerate([g.param1, g.param2, g.param3, g.param4]):
                check(same(v, p[i]), f"{where}: param {i + 1} is {v}, want {p[i]}")
            if w["frame"] == 2:
                continue
            check(abs(g.x / 1e7 - p[4]) <= 1.1e-7 and abs(g.y / 1e7 - p[5]) <= 1.1e-7, f"{where}: position {g.x}, {g.y}")
            check(same(g.z, p[6]), f"{where}: altitude {g.z}, want {p[6]}")
        # The planned ground speeds reach the vehicle: a spraying mission changes speed
        # between its transits and its swaths.
        speeds = [g.param2 for g in got if g.command == L.MAV_CMD_DO_CHANGE_SPEED]
        check(speeds == [w["params"][1] for w in want if w["command"] == L.MAV_CMD_DO_CHANGE_SPEED], f"{path}: speed items {speeds}")
        check(len(speeds) >= 1, f"{path}: no speed items")
        sprays = [g.param1 for g in got if g.command == L.MAV_CMD_DO_SPRAYER]
        check(sprays == [w["params"][0] for w in want if w["command"] == L.MAV_CMD_DO_SPRAYER], f"{path}: sprayer items {sprays}")
    finally:
        vehicle.stop = True
        vehicle.join(2.0)
        mavsdk.destroy()


for plan_path in sys.argv[1:]:
    check_file(plan_path)
finish("mavsdk")
